# The planar 2R manipulator of the lecture: two links in a vertical plane, gravity along -y.
# q1 is measured from the fixed x axis, q2 relative to link 1.
name: two_link_planar
description: Planar 2R manipulator (lecture example)

coordinates: [q1, q2]          # generalized coordinates, in vector order

parameters:                    # constants; the number is the default value
  m1: 1.0                      # link masses [kg]
  m2: 1.0
  l1: 1.0                      # length of link 1 [m]
  lc1: 0.5                     # distance from each joint to its link's centre of mass [m]
  lc2: 0.5
  I1: 0.083                    # inertias about the centres of mass [kg m^2]
  I2: 0.083
  g: 9.81

inputs:                        # a joint torque on each joint: tau_i does work tau_i * dq_i
  tau1: q1
  tau2: q2

gravity: [0, -g]

definitions:                   # named expressions, usable below
  x_elbow: l1*cos(q1)
  y_elbow: l1*sin(q1)

bodies:
  link1:
    mass: m1
    com: [lc1*cos(q1), lc1*sin(q1)]
    angle: q1                  # absolute orientation: omega_1 = q1'
    inertia: I1                # about the centre of mass
  link2:
    mass: m2
    com: [x_elbow + lc2*cos(q1 + q2), y_elbow + lc2*sin(q1 + q2)]
    angle: q1 + q2             # omega_2 = q1' + q2'
    inertia: I2

frames:                        # points of interest: frame_elbow(q), jacobian_elbow(q), ... in the code
  elbow: {body: link1, position: [l1 - lc1, 0, 0]}   # in link1's frame (at its com, along the link)
