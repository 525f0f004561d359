# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Measurements on running YADE scenes."""
import math

from yade import O


def collision(ids, max_steps=10**6, count_steps=False):
    """Run a binary collision set up by scenes.binary_collision until the contact ends.

    Returns (realised restitution, contact duration): relative normal speed after / before, and the
    time during which the interaction existed; with count_steps=True also the number of steps it existed."""
    r = collision_run(ids, max_steps)
    return (r["e"], r["duration"], r["steps"]) if count_steps else (r["e"], r["duration"])


def collision_run(ids, max_steps=10**6):
    """collision() with its cost: a dict of e (realised restitution), duration (time the interaction
    existed, the sum of its steps), steps (steps it existed), cpu and sim (time.process_time() spent in
    those steps but the first, and their simulated time: the cost of resolving the contact, free flight
    excluded) and cpu_onset (the first contact step's: it creates the contact's physics, e.g. the NSD
    law's calibration of its damping, a cost per contact that does not depend on the step)."""
    import time
    a, b = (O.bodies[i].state for i in ids)
    n = (b.pos - a.pos).normalized()
    v0 = (a.vel - b.vel).dot(n)
    t_start = t_end = None
    steps, cpu, sim, cpu_onset = 0, 0.0, 0.0, 0.0
    for _ in range(max_steps):
        c0 = time.process_time()
        O.step()
        dc = time.process_time() - c0
        touching = O.interactions.has(*ids) and O.interactions[ids[0], ids[1]].isReal
        if touching:
            steps += 1
            if t_start is None:
                t_start = O.time - O.dt
                cpu_onset = dc
            else:
                cpu += dc
                sim += O.dt
        if t_start is not None and not touching:
            t_end = O.time - O.dt
            break
    else:
        raise RuntimeError("collision did not end within max_steps")
    e = -(a.vel - b.vel).dot(n) / v0
    return {"e": e, "duration": t_end - t_start, "steps": steps, "cpu": cpu, "sim": sim, "cpu_onset": cpu_onset}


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
    """Translational kinetic energy of the bodies of O [J] (a clump counts once, its members not: they
    move with it); with rotational=True plus the rotational one, 1/2 w.I.w with w in the body's principal
    frame (State.inertia is diagonal there; for a clump the frame is not the global one)."""
    bodies = [b for b in O.bodies if b is not None and not b.isClumpMember]
    k = sum(0.5 * b.state.mass * b.state.vel.squaredNorm() for b in bodies)
    if rotational:
        for b in bodies:
            w, I = b.state.ori.conjugate() * b.state.angVel, b.state.inertia
            k += 0.5 * (I[0] * w[0] ** 2 + I[1] * w[1] ** 2 + I[2] * w[2] ** 2)
    return k


def run_until_still(rest, max_chunks, chunk, rotational=False):
    """Run the current scene in chunks of `chunk` steps until its kinetic energy (with rotational: rotations
    included) is below rest x the largest seen, at most max_chunks chunks; a kinetic energy that is not finite
    raises RuntimeError."""
    kmax = 0.0
    for _ in range(max_chunks):
        O.run(chunk, True)
        kin = kinetic_energy(rotational=rotational)
        if not math.isfinite(kin):
            raise RuntimeError("settling unstable: the kinetic energy is not finite")
        kmax = max(kmax, kin)
        if kmax > 0 and kin < rest * kmax:
            break


def settle_still(rest, max_chunks, chunk=500):
    """Run the current scene at its O.dt in chunks until its kinetic energy (rotations included) is below rest x the
    largest seen (at most max_chunks), then 4000 steps at half the exact limit of that state: the last rattling of a
    soft bed dies out there, far above a Rayleigh-based step."""
    from . import stability
    run_until_still(rest, max_chunks, chunk, rotational=True)
    O.dt = 0.5 * stability.scene_critical_dt(O)
    O.run(4000, True)
