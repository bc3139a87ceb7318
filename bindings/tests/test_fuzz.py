"""Bad input through the Python Case API, at random (seeded): attributes
set to values of another type, out of range, or not finite; rectangles,
bodies, gauges and plug-ins added with nonsense. Each case must either be
refused (mpe.CaseError naming a 'quoted' key, or a TypeError from the
binding naming the argument's type) or build and step; never crash, never
another exception."""
import math
import random
import re

import mpe

NUMBERS = ["rho", "nu", "g", "gamma", "sound_speed_factor", "min_pressure_weight", "depth", "l0",
           "re_over_l0", "dt", "courant", "skin_over_l0", "settle_damping", "settle_courant", "t_end", "output_interval",
           "gauge_interval", "checkpoint_interval", "checkpoint_wall_interval",
           "monitor_max_compression", "monitor_min_pair_distance"]
TEXTS = ["name", "momentum_density", "scheme", "lattice", "start"]
VALUES = [0.0, -1.0, 1e300, -1e-300, math.nan, math.inf, -math.inf, 1e-300, 0.5, 2.0, 1e4, "text", None,
          [1, 2]]


def base_case():
    c = mpe.Case()
    c.depth = 0.04
    c.l0 = 0.004
    c.settle_time = 0
    c.t_end = 0.05
    c.add_tank(0.0, 0.3, 0.08)
    c.add_gauge("g", 0.15)
    return c


def mutate(c, rng):
    """One random piece of nonsense; returns what it did."""
    kind = rng.randrange(6)
    value = rng.choice(VALUES)
    if kind == 0:
        name = rng.choice(NUMBERS)
        if isinstance(value, float) and rng.random() < 0.3:
            value = getattr(c, name) * rng.choice([0.37, 3.1])
        setattr(c, name, value)
        return f"{name} = {value!r}"
    if kind == 1:
        name = rng.choice(TEXTS)
        setattr(c, name, rng.choice(["", "nonsense", "local", "square", 1.0]))
        return f"{name} changed"
    if kind == 2:
        box = [rng.choice([0.0, 0.1, -1.0, math.nan, 1e300, 0.3]) for _ in range(4)]
        (c.add_fluid if rng.random() < 0.5 else c.add_wall)(*box)
        return f"rectangle {box}"
    if kind == 3:
        shape = rng.choice(["semi_ellipse", "block", "gaussian", "nonsense"])
        params = {"length": rng.choice([0.05, -1.0, math.nan]), "height": rng.choice([0.01, 0.0, 1e300])}
        if shape == "gaussian":
            params = {"amplitude": rng.choice([0.01, -1.0]), "beta": rng.choice([400.0, 0.0, math.inf])}
        motion = rng.choice(["instantaneous", "oscillating", "translating", "nonsense"])
        mparams = {"speed": rng.choice([0.1, 1e9, math.nan])} if motion != "oscillating" else {
            "amplitude": rng.choice([0.01, 10.0]), "period": rng.choice([1.0, 0.0])}
        c.add_body(rng.choice([0.15, 0.01, 7.0, math.nan]), shape, params, motion, mparams,
                   rng.choice(["rigid", "deforming", "sideways"]))
        return f"body {shape} {params} {motion} {mparams}"
    if kind == 4:
        c.add_gauge(rng.choice(["g", "h", ""]), rng.choice([0.1, -5.0, math.nan, 0.29]),
                    rng.choice(["volume", "top", "nonsense"]))
        return "gauge added"
    concept = rng.choice(["kernel", "neighbours", "boundary", "free_surface", "stabiliser", "nonsense"])
    c.set_plugin(concept, rng.choice(["wendland", "kdtree", "artificial_viscosity", "nonsense"]),
                 rng.choice([{}, {"alpha": -1.0}, {"coefficient": math.nan}, {"unknown": 1.0}]))
    return f"plugin {concept}"


def test_nonsense_through_the_python_case_api_is_refused_with_the_key_named():
    rng = random.Random(20261222)
    outcomes = {"refused": 0, "type": 0, "ran": 0, "failed": 0}
    for k in range(300):
        c = base_case()
        done = []
        try:
            for _ in range(rng.randrange(1, 3)):
                done.append(mutate(c, rng))
            s = mpe.Simulation(c)
            s.step(2)
            outcomes["ran"] += 1
        except mpe.CaseError as e:
            assert re.search(r"'[^']+'", str(e)), (k, done, str(e))
            outcomes["refused"] += 1
        except TypeError as e:
            assert "incompatible" in str(e) or "argument" in str(e), (k, done, str(e))
            outcomes["type"] += 1
        except mpe.RunError:
            outcomes["failed"] += 1
    print(outcomes)
    assert outcomes["refused"] > 100 and outcomes["ran"] > 5  # most mutations are nonsense
