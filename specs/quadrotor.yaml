# A quadrotor: a free rigid body (a floating joint in roll-pitch-yaw coordinates, the textbook's
# Lagrangian: q' is the velocity) with four rotors at the ends of its arms, each thrusting along
# the body's z axis. The rotors' drag torques are left out (add them as torque inputs).
#
#   lagrangegen derive specs/quadrotor.yaml --format latex --standalone -o quadrotor.tex
#   lagrangegen linearize specs/quadrotor.yaml --input "u1=m*g/4, u2=m*g/4, u3=m*g/4, u4=m*g/4"
name: quadrotor
description: a quadrotor, roll-pitch-yaw coordinates, four thrusts
coordinates: [x, y, z, phi, theta, psi]
parameters: {m: 1.2, l: 0.25, Jx: 0.011, Jy: 0.013, Jz: 0.021, g: 9.81}
gravity: [0, 0, -g]
bodies:
  frame: {parent: world, joint: {type: floating, orientation: zyx, coordinates: [x, y, z, phi, theta, psi]},
          mass: m, inertia: [Jx, Jy, Jz]}
inputs:
  u1: {force: [0, 0, 1], body: frame, at: [l, 0, 0], axes: body}
  u2: {force: [0, 0, 1], body: frame, at: [0, l, 0], axes: body}
  u3: {force: [0, 0, 1], body: frame, at: [-l, 0, 0], axes: body}
  u4: {force: [0, 0, 1], body: frame, at: [0, -l, 0], axes: body}
