# The Staubli RX-90 in the standard inertial parameters of Khalil and Dombre ("Modeling,
# Identification and Control of Robots", 2002): each link's mass M, first moment (MX, MY, MZ) and
# inertia (XX, ..., ZZ) about its frame's origin, in its frame; rotor inertia Ia; viscous Fv and
# Coulomb Fs friction. All 78 are parameters: the values below are placeholders of plausible
# size, not identified ones. Geometry: Khalil-Kleinfinger's table (modified DH: frame j from
# frame j-1 by Rx(alpha_j) Tx(d_j) Rz(theta_j) Tz(r_j); here a = d_j, d = r_j), D3 = RL4 = 0.45 m.
# SYMORO generates its inverse dynamics in 378 multiplications and 329 additions.
name: rx90
description: Staubli RX-90, general standard inertial parameters (Khalil and Dombre)

parameters:
  g: 9.81
  D3: 0.45
  RL4: 0.45
  XX1: 0.0
  XY1: 0.0
  XZ1: 0.0
  YY1: 0.0
  YZ1: 0.0
  ZZ1: 1.2
  MX1: 0.0
  MY1: 0.0
  MZ1: 0.0
  M1: 0.0
  Ia1: 3.0
  Fv1: 8.0
  Fs1: 6.0
  XX2: 0.45
  XY2: 0.0
  XZ2: -0.2
  YY2: 1.95
  YZ2: 0.0
  ZZ2: 1.7
  MX2: 4.0
  MY2: 0.0
  MZ2: 1.0
  M2: 20.0
  Ia2: 2.5
  Fv2: 8.0
  Fs2: 6.0
  XX3: 0.6935
  XY3: 0.0
  XZ3: 0.0
  YY3: 0.6375
  YZ3: 0.045
  ZZ3: 0.086
  MX3: 0.0
  MY3: -0.3
  MZ3: 2.25
  M3: 15.0
  Ia3: 1.5
  Fv3: 4.0
  Fs3: 3.0
  XX4: 0.0545
  XY4: 0.0
  XZ4: 0.0
  YY4: 0.032
  YZ4: 0.005
  ZZ4: 0.0425
  MX4: 0.0
  MY4: 0.25
  MZ4: -0.1
  M4: 5.0
  Ia4: 0.3
  Fv4: 2.0
  Fs4: 1.5
  XX5: 0.0046
  XY5: 0.0
  XZ5: 0.0
  YY5: 0.0046
  YZ5: 0.0
  ZZ5: 0.002
  MX5: 0.0
  MY5: 0.0
  MZ5: 0.03
  M5: 1.5
  Ia5: 0.3
  Fv5: 2.0
  Fs5: 1.5
  XX6: 0.00055
  XY6: 0.0
  XZ6: 0.0
  YY6: 0.00055
  YZ6: 0.0
  ZZ6: 0.0003
  MX6: 0.0
  MY6: 0.0
  MZ6: 0.005
  M6: 0.5
  Ia6: 0.2
  Fv6: 1.0
  Fs6: 1.0

chain:
  convention: modified_dh
  links:
    - joint: revolute
      coordinate: q1
      alpha: 0
      a: 0
      d: 0
      mass: M1
      first_moment: [MX1, MY1, MZ1]
      inertia: [XX1, YY1, ZZ1, XY1, XZ1, YZ1]
      motor: {inertia: Ia1}
      damping: Fv1
      coulomb: Fs1
    - joint: revolute
      coordinate: q2
      alpha: -pi/2
      a: 0
      d: 0
      mass: M2
      first_moment: [MX2, MY2, MZ2]
      inertia: [XX2, YY2, ZZ2, XY2, XZ2, YZ2]
      motor: {inertia: Ia2}
      damping: Fv2
      coulomb: Fs2
    - joint: revolute
      coordinate: q3
      alpha: 0
      a: D3
      d: 0
      mass: M3
      first_moment: [MX3, MY3, MZ3]
      inertia: [XX3, YY3, ZZ3, XY3, XZ3, YZ3]
      motor: {inertia: Ia3}
      damping: Fv3
      coulomb: Fs3
    - joint: revolute
      coordinate: q4
      alpha: pi/2
      a: 0
      d: RL4
      mass: M4
      first_moment: [MX4, MY4, MZ4]
      inertia: [XX4, YY4, ZZ4, XY4, XZ4, YZ4]
      motor: {inertia: Ia4}
      damping: Fv4
      coulomb: Fs4
    - joint: revolute
      coordinate: q5
      alpha: -pi/2
      a: 0
      d: 0
      mass: M5
      first_moment: [MX5, MY5, MZ5]
      inertia: [XX5, YY5, ZZ5, XY5, XZ5, YZ5]
      motor: {inertia: Ia5}
      damping: Fv5
      coulomb: Fs5
    - joint: revolute
      coordinate: q6
      alpha: pi/2
      a: 0
      d: 0
      mass: M6
      first_moment: [MX6, MY6, MZ6]
      inertia: [XX6, YY6, ZZ6, XY6, XZ6, YZ6]
      motor: {inertia: Ia6}
      damping: Fv6
      coulomb: Fs6
