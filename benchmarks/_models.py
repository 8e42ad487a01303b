"""Model builders shared by the benchmarks (hand-built LinearSystems, no vehicle knowledge)."""

from __future__ import annotations

import numpy as np

from railvib.core.system import Input, LinearSystem, OutputSet


def vehicle_like_chain(n: int = 24, n_inputs: int = 2, seed: int = 1) -> tuple[LinearSystem, OutputSet]:
    """A random, lightly damped spring–damper network of ``n`` masses driven by base displacements.

    Masses 100 kg – 40 t, springs 1e5 – 1e8 N/m, dampers 1e2 – 5e4 N s/m: a chain with random
    cross-links, grounded through the first ``n_inputs`` masses (the "wheelsets") by a spring and
    a damper each, which carry the prescribed displacement inputs. Outputs: the acceleration and
    displacement of the last mass, the velocity of the middle one and the force in the first
    ground spring–damper.
    """
    rng = np.random.default_rng(seed)
    m = np.diag(rng.uniform(100.0, 4e4, n))
    k = np.zeros((n, n))
    c = np.zeros((n, n))
    links = [(i, i + 1) for i in range(n - 1)] + [tuple(sorted(rng.choice(n, 2, replace=False))) for _ in range(n // 3)]
    for i, j in links:
        kv, cv = rng.uniform(1e5, 1e8), rng.uniform(1e2, 5e4)
        for mat, v in ((k, kv), (c, cv)):
            mat[i, i] += v
            mat[j, j] += v
            mat[i, j] -= v
            mat[j, i] -= v
    b0 = np.zeros((n, n_inputs))
    b1 = np.zeros((n, n_inputs))
    kg, cg = rng.uniform(1e6, 1e7, n_inputs), rng.uniform(1e3, 1e4, n_inputs)
    for j in range(n_inputs):
        k[j, j] += kg[j]
        c[j, j] += cg[j]
        b0[j, j], b1[j, j] = kg[j], cg[j]
    dofs = tuple(f"mass{i}.z" for i in range(n))
    system = LinearSystem(dofs, tuple(f"mass{i}" for i in range(n)), ("bounce",) * n, m, c, k,
                          tuple(Input(f"track{j}", "displacement") for j in range(n_inputs)), b0, b1)
    force_row = np.zeros(n)
    force_row[0] = -kg[0]
    force_in = np.zeros(n_inputs)
    force_in[0] = kg[0]
    zn = np.zeros(n)
    from railvib.core.system import Output

    tv = np.zeros(n_inputs)
    tv[0] = cg[0]
    crow = np.zeros(n)
    crow[0] = -cg[0]
    force = Output("force:ground0", "force", force_row, crow, zn, force_in, tv)
    outputs = OutputSet.stack([
        system.dof_output(dofs[-1], "acceleration"),
        system.dof_output(dofs[-1], "displacement"),
        system.dof_output(dofs[n // 2], "velocity"),
        force,
    ])
    return system, outputs


def vehicle_model(name: str = "emu-trailer") -> tuple[LinearSystem, OutputSet]:
    """A built-in vehicle's vertical system (unit forces and wheelset inputs) with carbody/unit outputs."""
    from railvib.models.vertical import vertical_system
    from railvib.spec import load_vehicle

    spec = load_vehicle(name)
    system = vertical_system(spec)
    outs = [f"acceleration:carbody@{spec.carbody.length / 2:.6g}", f"acceleration:carbody@{spec.carbody.length / 4:.6g}"]
    outs += [f"acceleration:{eq.name}" for eq in spec.equipment]
    outs += [f"force:{eq.name}.mounts" for eq in spec.equipment]
    return system, system.output_set(outs)


def model_from_args(args) -> tuple[LinearSystem, OutputSet, str, list[int]]:
    """The benchmark model: ``--vehicle NAME`` (all its inputs) or the random chain (``--dofs``, ``--inputs``)."""
    if getattr(args, "vehicle", None):
        system, outputs = vehicle_model(args.vehicle)
        return system, outputs, f"vehicle {args.vehicle}, {system.n} DOF", list(range(len(system.inputs)))
    system, outputs = vehicle_like_chain(args.dofs, args.inputs)
    return system, outputs, f"random chain, {args.dofs} DOF", list(range(args.inputs))
