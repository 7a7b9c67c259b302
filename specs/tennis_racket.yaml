# A tennis racket thrown spinning: a free rigid body (a floating joint: position and unit
# quaternion, the velocity in the racket's own axes) with three distinct principal moments. Spun
# about its intermediate axis (y: across the face), it turns over every few revolutions (the
# intermediate-axis or Dzhanibekov effect); spun about x (the handle) or z it spins on steadily.
# No gravity: in free fall it would not change the turning, only carry the racket down.
#
#   lagrangegen simulate specs/tennis_racket.yaml --duration 20 --plot flip.png \
#       --initial "racket_wx=0.05, racket_wy=10, racket_wz=0.01"
name: tennis_racket
description: a tennis racket spinning freely (the intermediate-axis theorem)
coordinates: []
parameters: {m: 0.34, J1: 0.0006, J2: 0.0153, J3: 0.0159}
bodies:
  racket: {joint: {type: floating}, mass: m, inertia: [J1, J2, J3]}
