# A SCARA arm (the kinematics of an Adept Cobra 600, illustrative masses): two revolute joints
# about vertical axes, a prismatic quill and a revolute wrist; standard DH.
name: scara
description: SCARA arm with a prismatic joint (illustrative parameters)

parameters:
  g: 9.81

chain:
  convention: dh
  links:
    - {joint: revolute, coordinate: q1, d: 0.387, a: 0.325,
       mass: 8.0, com: [-0.16, 0, 0], inertia: [0.02, 0.09, 0.09]}
    - {joint: revolute, coordinate: q2, a: 0.275, alpha: pi,
       mass: 5.0, com: [-0.13, 0, 0.02], inertia: [0.01, 0.04, 0.04, 0, 0.002, 0]}
    - {joint: prismatic, coordinate: d3,       # the quill moves along z2 by d = d3
       mass: 1.0, com: [0, 0, -0.1], inertia: [0.004, 0.004, 0.0002],
       damping: 5.0}
    - {joint: revolute, coordinate: q4,
       mass: 0.5, com: [0, 0, 0.02], inertia: [0.0005, 0.0005, 0.0008],
       motor: {inertia: 1.0e-5, ratio: 50}}
