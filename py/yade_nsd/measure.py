"""Measurements on running YADE scenes."""
from yade import O


def collision(ids, max_steps=10**6):
    """Run a binary collision set up by scenes.binary_collision until the contact ends.

    Returns (realised restitution, contact duration): relative normal speed after / before, and the
    time during which the interaction existed."""
    a, b = (O.bodies[i].state for i in ids)
    n = (b.pos - a.pos).normalized()
    v0 = (a.vel - b.vel).dot(n)
    t_start = t_end = None
    for _ in range(max_steps):
        O.step()
        touching = O.interactions.has(*ids) and O.interactions[ids[0], ids[1]].isReal
        if touching and t_start is None:
            t_start = O.time - O.dt
        if t_start is not None and not touching:
            t_end = O.time - O.dt
            break
    else:
        raise RuntimeError("collision did not end within max_steps")
    return -(a.vel - b.vel).dot(n) / v0, t_end - t_start


def column_overlaps(ids):
    """Overlaps of the contacts below each sphere of a column built by scenes.column_1d, top sphere first
    (index i-1 for particle i counted from the top), the last one being the floor contact."""
    out = []
    floor = 0
    below = [floor] + list(ids[:-1])
    for body, under in zip(ids, below):
        I = O.interactions[under, body]
        out.append(I.geom.penetrationDepth)
    return out[::-1]


def kinetic_energy(rotational=False):
    """Translational kinetic energy of all bodies of O [J]; with rotational=True plus the rotational one
    about the principal axes (State.inertia)."""
    k = sum(0.5 * b.state.mass * b.state.vel.squaredNorm() for b in O.bodies)
    if rotational:
        for b in O.bodies:
            w, I = b.state.angVel, b.state.inertia
            k += 0.5 * (I[0] * w[0] ** 2 + I[1] * w[1] ** 2 + I[2] * w[2] ** 2)
    return k
