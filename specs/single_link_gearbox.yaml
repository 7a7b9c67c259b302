# A single link driven by a motor through a gearbox of ratio n:1 (theta_l = theta_m / n).
# The link's inertia J_l is about its pivot, its centre of mass at distance l from it.
# Expected: J theta_m'' + B theta_m' + C sin(theta_m / n) = u with
#   J = J_m + J_l/n^2,  B = B_m + B_l/n^2,  C = M g l / n.
# With n = 1 and no input this is the pendulum.
name: single_link_gearbox
description: Single link manipulator with gear box

coordinates: [theta_m]         # motor angle

parameters:
  J_m: 0.001                   # rotor inertia [kg m^2]
  J_l: 0.1                     # link inertia about the pivot [kg m^2]
  M: 1.0                       # link mass [kg]
  l: 0.3                       # pivot to centre of mass [m]
  n: 50.0                      # gear ratio
  B_m: 0.0001                  # viscous friction, motor side [N m s]
  B_l: 0.01                    # viscous friction, link side [N m s]
  g: 9.81

inputs:
  u: theta_m                   # motor torque

gears:
  - {driver: theta_m, driven: theta_l, ratio: n}

bodies:
  rotor: {angle: theta_m, inertia: J_m}
  link: {angle: theta_l, inertia: J_l}   # inertia about the pivot, which stays fixed

potential:                     # extra potential energy terms: the link's weight
  - M*g*l*(1 - cos(theta_l))

dampers:
  - {coefficient: B_m, on: theta_m}
  - {coefficient: B_l, on: theta_l}
