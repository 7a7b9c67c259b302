# The Unimation PUMA 560, standard Denavit-Hartenberg parameters, with the dynamic parameters of
# P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters reported for
# the PUMA 560 robot", ICRA 1994, as in the Robotics Toolbox (mdl_puma560): link masses, centres
# of mass and inertias in the link frames, motor (armature) inertias Jm and gear ratios G.
# Viscous friction: the toolbox gives B at the motor; at the joint it is B G^2. Coulomb friction
# is symmetric here: the mean of the toolbox's two directions, times |G|, smoothed by tanh.
# The consensus inertias are not all a rigid body's: link 1 has only the moment about its joint
# axis (0.35), and link 3's 0.086 exceeds the sum of its other two moments; `lagrangegen check`
# reports that (exit 1) and verifies every other property.
name: puma560
description: Unimation PUMA 560 (Corke and Armstrong-Helouvry 1994 parameters)

parameters:
  g: 9.81

chain:
  convention: dh               # standard (distal) DH: frame i from i-1 by Rz(theta) Tz(d) Tx(a) Rx(alpha)
  links:
    - joint: revolute
      coordinate: q1
      d: 0.672                 # mounting surface to shoulder axis
      alpha: pi/2
      mass: 0                  # no value is known; it does not enter the equations
      com: [0, 0, 0]
      inertia: [0, 0.35, 0]    # Ixx, Iyy, Izz about the centre of mass, link axes
      motor: {inertia: 200e-6, ratio: -62.6111}
      damping: 1.48e-3*62.6111**2
      coulomb: (0.395 + 0.435)/2*62.6111
      coulomb_smoothing: 0.01
    - joint: revolute
      coordinate: q2
      a: 0.4318
      mass: 17.4
      com: [-0.3638, 0.006, 0.2275]
      inertia: [0.13, 0.524, 0.539]
      motor: {inertia: 200e-6, ratio: 107.815}
      damping: 0.817e-3*107.815**2
      coulomb: (0.126 + 0.071)/2*107.815
      coulomb_smoothing: 0.01
    - joint: revolute
      coordinate: q3
      d: 0.15005
      a: 0.0203
      alpha: -pi/2
      mass: 4.8
      com: [-0.0203, -0.0141, 0.070]
      inertia: [0.066, 0.086, 0.0125]
      motor: {inertia: 200e-6, ratio: -53.7063}
      damping: 1.38e-3*53.7063**2
      coulomb: (0.132 + 0.105)/2*53.7063
      coulomb_smoothing: 0.01
    - joint: revolute
      coordinate: q4
      d: 0.4318
      alpha: pi/2
      mass: 0.82
      com: [0, 0.019, 0]
      inertia: [1.8e-3, 1.3e-3, 1.8e-3]
      motor: {inertia: 33e-6, ratio: 76.0364}
      damping: 71.2e-6*76.0364**2
      coulomb: (11.2e-3 + 16.9e-3)/2*76.0364
      coulomb_smoothing: 0.01
    - joint: revolute
      coordinate: q5
      alpha: -pi/2
      mass: 0.34
      com: [0, 0, 0]
      inertia: [0.3e-3, 0.4e-3, 0.3e-3]
      motor: {inertia: 33e-6, ratio: 71.923}
      damping: 82.6e-6*71.923**2
      coulomb: (9.26e-3 + 14.5e-3)/2*71.923
      coulomb_smoothing: 0.01
    - joint: revolute
      coordinate: q6
      mass: 0.09
      com: [0, 0, 0.032]
      inertia: [0.15e-3, 0.15e-3, 0.04e-3]
      motor: {inertia: 33e-6, ratio: 76.686}
      damping: 36.7e-6*76.686**2
      coulomb: (3.96e-3 + 10.5e-3)/2*76.686
      coulomb_smoothing: 0.01

# No coordinates, gravity or inputs given: the coordinates are the links' (q1 ... q6), gravity
# is [0, 0, -g] because a parameter g exists, and each joint has a torque tau_q1 ... tau_q6.
