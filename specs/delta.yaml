# A Delta-like spatial parallel robot: three legs 120 degrees apart, each a motor angle t_k at
# the base (its arm swings in the vertical plane through the axis), a universal joint at the elbow
# (u_k, v_k) and a forearm whose end is pinned to the moving platform (a loop: 3 equations each).
# The platform translates (x, y, z on three prismatic joints). 12 coordinates, 9 constraint
# equations: 3 degrees of freedom, the platform's position; the motors t1, t2, t3 drive it.
#
#   lagrangegen derive specs/delta.yaml --format c -o delta/
#   lagrangegen check specs/delta.yaml                          # 3 degrees of freedom
name: delta
description: a Delta-like parallel robot, three RUS legs and a translating platform
coordinates: [t1, u1, v1, t2, u2, v2, t3, u3, v3, x, y, z]
parameters: {R: 0.2, r: 0.05, La: 0.25, Lb: 0.5, ma: 0.3, mb: 0.1, mp: 0.5, g: 9.81}
gravity: [0, 0, -g]
bodies:
  arm1: {parent: world, joint: {type: revolute, coordinate: t1, axis: [0, 1, 0],
                                  origin: {xyz: [R*1, R*0, 0], rpy: [0, 0, 0]}},
         mass: ma, com: [La/2, 0, 0], inertia: [0, ma*La**2/12, ma*La**2/12]}
  elbow1: {parent: arm1, joint: {type: revolute, coordinate: u1, axis: [1, 0, 0], origin: {xyz: [La, 0, 0]}},
           mass: 0}
  fore1: {parent: elbow1, joint: {type: revolute, coordinate: v1, axis: [0, 1, 0]},
          mass: mb, com: [Lb/2, 0, 0], inertia: [0, mb*Lb**2/12, mb*Lb**2/12]}
  arm2: {parent: world, joint: {type: revolute, coordinate: t2, axis: [0, 1, 0],
                                  origin: {xyz: [R*-0.5, R*0.866025403784, 0], rpy: [0, 0, 2.0943951023932]}},
         mass: ma, com: [La/2, 0, 0], inertia: [0, ma*La**2/12, ma*La**2/12]}
  elbow2: {parent: arm2, joint: {type: revolute, coordinate: u2, axis: [1, 0, 0], origin: {xyz: [La, 0, 0]}},
           mass: 0}
  fore2: {parent: elbow2, joint: {type: revolute, coordinate: v2, axis: [0, 1, 0]},
          mass: mb, com: [Lb/2, 0, 0], inertia: [0, mb*Lb**2/12, mb*Lb**2/12]}
  arm3: {parent: world, joint: {type: revolute, coordinate: t3, axis: [0, 1, 0],
                                  origin: {xyz: [R*-0.5, R*-0.866025403784, 0], rpy: [0, 0, 4.18879020478639]}},
         mass: ma, com: [La/2, 0, 0], inertia: [0, ma*La**2/12, ma*La**2/12]}
  elbow3: {parent: arm3, joint: {type: revolute, coordinate: u3, axis: [1, 0, 0], origin: {xyz: [La, 0, 0]}},
           mass: 0}
  fore3: {parent: elbow3, joint: {type: revolute, coordinate: v3, axis: [0, 1, 0]},
          mass: mb, com: [Lb/2, 0, 0], inertia: [0, mb*Lb**2/12, mb*Lb**2/12]}
  slide_x: {parent: world, joint: {type: prismatic, coordinate: x, axis: [1, 0, 0]}, mass: 0}
  slide_y: {parent: slide_x, joint: {type: prismatic, coordinate: y, axis: [0, 1, 0]}, mass: 0}
  platform: {parent: slide_y, joint: {type: prismatic, coordinate: z, axis: [0, 0, 1]}, mass: mp}
inputs:
  motor1: t1
  motor2: t2
  motor3: t3
constraints:
  - {name: leg1, loop: {a: {body: fore1, point: [Lb, 0, 0]}, b: {body: platform, point: [r*1, r*0, 0]}}}
  - {name: leg2, loop: {a: {body: fore2, point: [Lb, 0, 0]}, b: {body: platform, point: [r*-0.5, r*0.866025403784, 0]}}}
  - {name: leg3, loop: {a: {body: fore3, point: [Lb, 0, 0]}, b: {body: platform, point: [r*-0.5, r*-0.866025403784, 0]}}}
independent: [x, y, z]
