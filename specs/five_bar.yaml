# A planar five-bar parallel robot: two motors at (0, 0) and (w, 0) drive the arms, each arm
# carries a forearm, and the forearms' ends are pinned together at the tool (a loop: 2 equations).
# Relative angles, bodies on joints: b1, b2 are the forearms' angles to their arms. Two degrees
# of freedom, the motor angles a1, a2 (independent).
#
#   lagrangegen derive specs/five_bar.yaml --format c -o five_bar/
#   lagrangegen check specs/five_bar.yaml                       # 2 degrees of freedom
name: five_bar
description: a planar five-bar parallel robot, two motors, the forearms pinned at the tool
coordinates: [a1, b1, a2, b2]
parameters: {m: 0.4, L: 0.3, M: 0.5, K: 0.45, w: 0.2, g: 9.81}
gravity: [0, -g, 0]
bodies:
  arm1: {parent: world, joint: {type: revolute, coordinate: a1, axis: [0, 0, 1]},
         mass: m, com: [L/2, 0, 0], inertia: [0, m*L**2/12, m*L**2/12]}
  fore1: {parent: arm1, joint: {type: revolute, coordinate: b1, axis: [0, 0, 1], origin: {xyz: [L, 0, 0]}},
          mass: M, com: [K/2, 0, 0], inertia: [0, M*K**2/12, M*K**2/12]}
  arm2: {parent: world, joint: {type: revolute, coordinate: a2, axis: [0, 0, 1], origin: {xyz: [w, 0, 0]}},
         mass: m, com: [L/2, 0, 0], inertia: [0, m*L**2/12, m*L**2/12]}
  fore2: {parent: arm2, joint: {type: revolute, coordinate: b2, axis: [0, 0, 1], origin: {xyz: [L, 0, 0]}},
          mass: M, com: [K/2, 0, 0], inertia: [0, M*K**2/12, M*K**2/12]}
inputs:
  motor1: a1
  motor2: a2
constraints:
  - {name: tool, loop: {a: {body: fore1, point: [K, 0, 0]}, b: {body: fore2, point: [K, 0, 0]}}, axes: [x, y]}
independent: [a1, a2]
