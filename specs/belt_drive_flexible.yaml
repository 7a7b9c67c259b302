# Belt drive with a flexible belt: motor and load turn independently, joined by the belt,
# which acts as a spring on its stretch x = r_m theta_m - r_l theta_l.
# Two degrees of freedom, one input: underactuated.
name: belt_drive_flexible
description: Belt drive, flexible belt (2 DOF, underactuated)

coordinates: [theta_m, theta_l]

parameters:
  J_m: 0.01                    # motor and pulley inertia [kg m^2]
  J_l: 0.5                     # load inertia [kg m^2]
  r_m: 0.02                    # pulley radii [m]
  r_l: 0.1
  k: 20000.0                   # belt stiffness [N/m]

inputs:
  tau: theta_m                 # only the motor is driven

definitions:
  stretch: r_m*theta_m - r_l*theta_l   # belt stretch x

bodies:
  motor: {angle: theta_m, inertia: J_m}
  load: {angle: theta_l, inertia: J_l}

springs:
  - {stiffness: k, on: stretch}        # V = k/2 * x^2
