# Belt drive with a rigid belt: the load angle follows the motor angle, theta_l = theta_m / N.
# One degree of freedom. Expected: (J_m + J_l/N^2) theta_m'' + (B_m + B_l/N^2) theta_m' = tau.
name: belt_drive_rigid
description: Belt drive, rigid belt (1 DOF)

coordinates: [theta_m]         # the motor angle is the only coordinate

parameters:
  J_m: 0.01                    # motor and pulley inertia [kg m^2]
  J_l: 0.5                     # load inertia [kg m^2]
  N: 5.0                       # transmission ratio
  B_m: 0.001                   # viscous friction on the motor side [N m s]
  B_l: 0.05                    # viscous friction on the load side [N m s]

inputs:
  tau: theta_m                 # motor torque

gears:                         # driven := driver / ratio; theta_l is a name, not a coordinate
  - {driver: theta_m, driven: theta_l, ratio: N}

bodies:                        # bodies with only rotational inertia: no centre of mass needed
  motor: {angle: theta_m, inertia: J_m}
  load: {angle: theta_l, inertia: J_l}

dampers:                       # Rayleigh dissipation b/2 * (d(on)/dt)^2
  - {coefficient: B_m, on: theta_m}
  - {coefficient: B_l, on: theta_l}
