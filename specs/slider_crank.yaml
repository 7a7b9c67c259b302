# A slider-crank (a piston engine, a press): the crank turns about the origin, the connecting rod
# joins its end to the piston, which slides along the x axis. Absolute coordinates (the crank
# angle theta, the rod's angle phi, the piston's position s) tied by the pin's two equations;
# one degree of freedom, the crank angle.
#
#   lagrangegen derive specs/slider_crank.yaml --format latex --standalone -o slider_crank.tex
#   lagrangegen simulate specs/slider_crank.yaml --initial "theta=0.5, theta'=8" --duration 2
name: slider_crank
description: a slider-crank, crank angle, rod angle and piston position tied by the pin
coordinates: [theta, phi, s]
parameters: {m1: 0.5, m2: 0.8, m3: 1.5, r: 0.2, l: 0.6, g: 9.81, c: 2.0}
gravity: [0, -g]
bodies:
  crank: {mass: m1, com: [r/2*cos(theta), r/2*sin(theta)], angle: theta, inertia: m1*r**2/12}
  rod: {mass: m2, com: [r*cos(theta) + l/2*cos(phi), r*sin(theta) + l/2*sin(phi)], angle: phi,
        inertia: m2*l**2/12}
  piston: {mass: m3, com: [s, 0]}
dampers:
  - {on: s, coefficient: c}    # the piston's viscous friction
inputs:
  torque: theta
constraints:
  - {name: pin, holonomic: [r*cos(theta) + l*cos(phi) - s, r*sin(theta) + l*sin(phi)]}
independent: [theta]
