# A double pendulum of two point masses on massless rods, angles measured from the downward
# vertical (absolute angles, not relative ones). No inputs: a passive system.
name: double_pendulum
description: Double pendulum, point masses, absolute angles

coordinates: [theta1, theta2]

parameters:
  m1: 1.0
  m2: 1.0
  l1: 1.0
  l2: 1.0
  g: 9.81

gravity: [0, -g]

definitions:                   # the first mass's position, reused by the second
  x1: l1*sin(theta1)
  y1: -l1*cos(theta1)

bodies:
  bob1:
    mass: m1
    com: [x1, y1]              # a point mass: no angle, no inertia
  bob2:
    mass: m2
    com: [x1 + l2*sin(theta2), y1 - l2*cos(theta2)]
