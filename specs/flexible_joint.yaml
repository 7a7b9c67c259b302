# A flexible-joint link (Spong's model): the motor angle theta (after the gearbox) and the link
# angle q are two coordinates, joined by a torsional spring of stiffness k in the joint; the
# motor torque acts on theta only. The link is a one-link chain swinging in a vertical plane
# about a horizontal axis; the rotor is a separate body with only rotational inertia.
name: flexible_joint
description: Single link with a flexible joint (Spong model)

coordinates: [q, theta]        # link angle, motor angle; the chain's coordinate q is among them

parameters:
  m: 1.0                       # link mass [kg]
  lc: 0.3                      # joint to the link's centre of mass [m]
  I: 0.01                      # link inertia about its centre of mass [kg m^2]
  J: 0.02                      # rotor inertia, reflected through the gearbox [kg m^2]
  k: 100.0                     # joint stiffness [N m/rad]
  b: 0.05                      # motor-side viscous friction [N m s]
  g: 9.81

inputs:
  tau: theta                   # given explicitly: only the motor is driven

chain:
  convention: dh
  base:                        # frame 0 turned so that the joint axis z0 is horizontal
    rotation: [[x, pi/2]]
  links:
    - {joint: revolute, coordinate: q, mass: m, com: [lc, 0, 0], inertia: [0, I, I]}

bodies:
  rotor: {angle: theta, inertia: J}

springs:
  - {stiffness: k, on: q - theta}

dampers:
  - {coefficient: b, on: theta}
