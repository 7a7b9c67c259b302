# A spherical pendulum: a rigid rod on a ball joint, in three dimensions.
# Orientation as elementary rotations about the body's current axes: first phi about z
# (azimuth), then theta about the new y axis (tilt from the downward vertical).
name: spherical_pendulum
description: Spherical pendulum, a rigid rod on a ball joint (spatial body)

coordinates: [theta, phi]

parameters:
  m: 1.0                       # mass [kg]
  l: 0.5                       # pivot to centre of mass [m]
  Ixx: 0.02                    # inertia about the centre of mass, body axes [kg m^2]
  Iyy: 0.02
  Izz: 0.001                   # about the rod's own axis
  g: 9.81

gravity: [0, 0, -g]            # three components: a spatial system

bodies:
  rod:
    mass: m
    com: [-l*sin(theta)*cos(phi), -l*sin(theta)*sin(phi), -l*cos(theta)]   # world frame
    rotation: [[z, phi], [y, theta]]     # world-from-body = Rz(phi) Ry(theta)
    inertia: [Ixx, Iyy, Izz]             # or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], or a 3x3 matrix
