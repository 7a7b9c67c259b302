"""A body's inertial parameters in the standard form: the triple (mass m, first moment
h = m c, rotational inertia J about the frame's origin), all in one frame's axes. The recursions
(derivation.spatial) and the regressor take links so: linear in the ten parameters, and a
description may give them so directly (`first_moment`, `inertia_about: origin`), which then costs
the generated code no conversion."""

from __future__ import annotations

from lagrangegen.algebra import E


def about_origin(mass, com, about_com):
    """The triple of a body with its centre of mass at `com` and the rotational inertia
    `about_com` about it (the parallel-axis theorem)."""
    return mass, com * mass, about_com + (E.eye(3) * dot(com, com) - com * com.T) * mass


def com_form(inertia):
    """(com, rotational inertia about it) of a triple: c = h / m, J - m (|c|^2 1 - c c^T). A body
    without mass has its com at the origin (its first moment must be zero)."""
    mass, moment, rotational = inertia
    if mass == 0:
        return E.zeros(3, 1), rotational
    com = moment / mass
    return com, rotational - (E.eye(3) * dot(com, com) - com * com.T) * mass


def placed(inertia, rotation, offset):
    """A triple given in a frame that sits at `offset` turned by `rotation` in another, in that
    other frame: with h' = R h, rotational
    R J R^T + m ((p.p) 1 - p p^T) + 2 (p.h') 1 - p h'^T - h' p^T, first moment h' + m p."""
    mass, moment, rotational = inertia
    turned = rotation * moment
    shifted = (E.eye(3) * dot(offset, offset) - offset * offset.T) * mass + moved_rotational(offset, turned)
    return (mass, turned + offset * mass, rotation * rotational * rotation.T + shifted)


def moved(inertia, given, rotation, offset):
    """(triple, com form) of a body in a frame where its own sits at `offset` turned by
    `rotation`, from its triple and, where it was given so, its com form `given` (com, inertia
    about the com; None where the triple was given): moving the com first and applying the
    parallel-axis theorem once costs fewer products with symbolic parameters (the PUMA's inverse
    dynamics 942 operations against 983)."""
    if given is None:
        return placed(inertia, rotation, offset), None
    com, about = rotation * given[0] + offset, rotation * given[1] * rotation.T
    return about_origin(inertia[0], com, about), (com, about)


def moved_rotational(a, b):
    """2 (a.b) 1 - a b^T - b a^T: the part of (c.c) 1 - c c^T bilinear in a and b where c = a + b
    (the cross term of the parallel-axis theorem), and its rate at c = a moving with c' = b."""
    return E.eye(3) * (2 * dot(a, b)) - a * b.T - b * a.T


def dot(a, b):
    return E.Add(*[x * y for x, y in zip(a, b)])
