# A mass on a spring, pushed by a force: the smallest system there is.
# Expected: m x'' + k x = force.
name: spring_mass
description: Mass on a linear spring, driven by a force

coordinates: [x]               # one generalized coordinate: the position of the mass

parameters:                    # constant symbols; each number is the default value
  m: 1.0                       # mass [kg]
  k: 100.0                     # spring stiffness [N/m]

inputs:
  force: x                     # a force acting along x (it does the work force * dx)

bodies:
  mass:
    mass: m
    com: [x, 0]                # centre of mass in the plane: moves along the x axis

springs:                       # potential energy k/2 * (on - rest)^2
  - {stiffness: k, on: x}      # rest defaults to 0
