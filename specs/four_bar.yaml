# A four-bar linkage (crank-rocker): the crank turns about the origin, the coupler hangs from the
# crank's end, the rocker turns about (d, 0); the coupler's far end is pinned to the rocker's
# (a loop: 2 equations in the plane, its multipliers the pin's force on the coupler in world axes).
# Relative angles, bodies on joints: q2 is the coupler's angle to the crank. One degree of
# freedom: the reduced equation is in the crank angle q1 (independent).
#
#   lagrangegen derive specs/four_bar.yaml                      # the equations with multipliers, reduced
#   lagrangegen simulate specs/four_bar.yaml --initial q1=1.0 --duration 5 --plot four_bar.png
#   lagrangegen check specs/four_bar.yaml                       # 1 degree of freedom
name: four_bar
description: a four-bar linkage (crank, coupler, rocker) closed by a pin
coordinates: [q1, q2, q3]
parameters: {m1: 1.0, m2: 0.7, m3: 1.3, l1: 0.4, l2: 1.0, l3: 0.8, d: 0.9, g: 9.81}
gravity: [0, -g, 0]
bodies:
  crank: {parent: world, joint: {type: revolute, coordinate: q1, axis: [0, 0, 1]},
          mass: m1, com: [l1/2, 0, 0], inertia: [0, m1*l1**2/12, m1*l1**2/12]}
  coupler: {parent: crank, joint: {type: revolute, coordinate: q2, axis: [0, 0, 1], origin: {xyz: [l1, 0, 0]}},
            mass: m2, com: [l2/2, 0, 0], inertia: [0, m2*l2**2/12, m2*l2**2/12]}
  rocker: {parent: world, joint: {type: revolute, coordinate: q3, axis: [0, 0, 1], origin: {xyz: [d, 0, 0]}},
           mass: m3, com: [l3/2, 0, 0], inertia: [0, m3*l3**2/12, m3*l3**2/12]}
inputs:
  torque: q1                   # the motor on the crank
constraints:
  - {name: pin, loop: {a: {body: coupler, point: [l2, 0, 0]}, b: {body: rocker, point: [l3, 0, 0]}}, axes: [x, y]}
independent: [q1]
