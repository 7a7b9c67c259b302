# The cart-pole (inverted pendulum on a cart): a force pushes the cart; the pole is free.
# theta is the pole's angle from the upright, positive clockwise seen from the front.
name: cart_pole
description: Cart-pole, a pole on a cart pushed by a horizontal force (underactuated)

coordinates: [x, theta]

parameters:
  M: 1.0                       # cart mass [kg]
  m: 0.1                       # pole mass [kg]
  l: 0.5                       # pivot to the pole's centre of mass [m]
  I: 0.0083                    # pole inertia about its centre of mass [kg m^2]
  b: 0.1                       # cart friction [N s/m]
  g: 9.81

inputs:
  force: x                     # horizontal force on the cart

gravity: [0, -g]

bodies:
  cart:
    mass: M
    com: [x, 0]
  pole:
    mass: m
    com: [x + l*sin(theta), l*cos(theta)]
    angle: -theta              # counter-clockwise rotation about z is positive
    inertia: I

dampers:
  - {coefficient: b, on: x}
