# A three-joint anthropomorphic arm (base yaw, shoulder, elbow) with symbolic parameters: link
# lengths, centres of mass along each link's x axis and diagonal inertias, all as symbols.
name: arm3
description: Spatial 3R anthropomorphic arm with symbolic parameters

parameters:
  d1: null        # null: no default; give a value when evaluating the generated code
  a2: null
  a3: null
  m1: null
  m2: null
  m3: null
  c2: null        # centre of mass of link 2 at x = -c2 in frame 2 (frame 2 sits at its far end)
  c3: null
  Ix1: null
  Iy1: null
  Iz1: null
  Ix2: null
  Iy2: null
  Iz2: null
  Ix3: null
  Iy3: null
  Iz3: null
  g: 9.81

chain:
  convention: dh
  links:
    - {joint: revolute, coordinate: q1, d: d1, alpha: pi/2,
       mass: m1, com: [0, 0, 0], inertia: [Ix1, Iy1, Iz1]}
    - {joint: revolute, coordinate: q2, a: a2,
       mass: m2, com: [-c2, 0, 0], inertia: [Ix2, Iy2, Iz2]}
    - {joint: revolute, coordinate: q3, a: a3,
       mass: m3, com: [-c3, 0, 0], inertia: [Ix3, Iy3, Iz3]}
