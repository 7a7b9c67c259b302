# The Franka Emika Panda, modified (Craig) Denavit-Hartenberg parameters, with the dynamic
# parameters identified by C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca,
# "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters
# Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019: masses, centres of mass and inertia
# tensors [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centres of mass, in the link frames.
# Their friction model (a sigmoid per joint) is left out; the rigid-body model is complete.
name: panda
description: Franka Emika Panda (Gaz et al. 2019 parameters)

parameters:
  g: 9.81

chain:
  convention: modified_dh      # frame i from i-1 by Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)
  links:
    - {joint: revolute, coordinate: q1, a: 0, alpha: 0, d: 0.333,
       mass: 4.970684, com: [3.875e-03, 2.081e-03, -4.762e-02],
       inertia: [7.0337e-01, 7.0661e-01, 9.1170e-03, -1.3900e-04, 6.7720e-03, 1.9169e-02]}
    - {joint: revolute, coordinate: q2, a: 0, alpha: -pi/2, d: 0,
       mass: 0.646926, com: [-3.141e-03, -2.872e-02, 3.495e-03],
       inertia: [7.9620e-03, 2.8110e-02, 2.5995e-02, -3.9250e-03, 1.0254e-02, 7.0400e-04]}
    - {joint: revolute, coordinate: q3, a: 0, alpha: pi/2, d: 0.316,
       mass: 3.228604, com: [2.7518e-02, 3.9252e-02, -6.6502e-02],
       inertia: [3.7242e-02, 3.6155e-02, 1.0830e-02, -4.7610e-03, -1.1396e-02, -1.2805e-02]}
    - {joint: revolute, coordinate: q4, a: 0.0825, alpha: pi/2, d: 0,
       mass: 3.587895, com: [-5.317e-02, 1.04419e-01, 2.7454e-02],
       inertia: [2.5853e-02, 1.9552e-02, 2.8323e-02, 7.7960e-03, -1.3320e-03, 8.6410e-03]}
    - {joint: revolute, coordinate: q5, a: -0.0825, alpha: -pi/2, d: 0.384,
       mass: 1.225946, com: [-1.1953e-02, 4.1065e-02, -3.8437e-02],
       inertia: [3.5549e-02, 2.9474e-02, 8.6270e-03, -2.1170e-03, -4.0370e-03, 2.2900e-04]}
    - {joint: revolute, coordinate: q6, a: 0, alpha: pi/2, d: 0,
       mass: 1.666555, com: [6.0149e-02, -1.4117e-02, -1.0517e-02],
       inertia: [1.9640e-03, 4.3540e-03, 5.4330e-03, 1.0900e-04, -1.1580e-03, 3.4100e-04]}
    - {joint: revolute, coordinate: q7, a: 0.088, alpha: pi/2, d: 0,
       mass: 7.35522e-01, com: [1.0517e-02, -4.252e-03, 6.1597e-02],
       inertia: [1.2516e-02, 1.0027e-02, 4.8150e-03, -4.2800e-04, -1.1960e-03, -7.4100e-04]}

frames:                        # points of interest; link7 (the last link) has a frame of its own too
  flange: {body: link7, position: [0, 0, 0.107]}      # the flange, 0.107 m along joint 7's axis
