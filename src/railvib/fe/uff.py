"""UFF (universal file) import and export of :class:`ModalData` through pyuff (an optional dependency).

Written: one nodes dataset (2411, or the older 15) with the node coordinates, then one dataset 55
("data at nodes", analysis type 2 = normal mode, 3 values per node = ux, uy, uz) per mode with the
frequency, modal mass 1 and the viscous damping ratio; the mode's label is in ID line 2. A units
dataset 164 (SI, factors 1) comes first.

Read: the first nodes dataset (2411 or 15) and every normal-mode dataset 55; nodes that are in no 55 set
are dropped, and every 55 set must give the same nodes. A units dataset 164 converts to SI: its factors
divide file values into SI ones (length L, force F, so mass F/L), coordinates become x / L and
mass-normalised shapes φ · sqrt(F / L) / L; without a 164 dataset the file must be SI.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railvib.errors import SpecError
from railvib.fe.modal_data import ModalData


def _pyuff():
    try:
        import pyuff
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise SpecError("UFF: reading or writing needs pyuff, expected it installed (pip install railvib[io])") from exc
    return pyuff


def write_uff(data: ModalData, path: str | Path, nodes_dataset: int = 2411) -> Path:
    """Write ``data`` to a UFF file (nodes dataset 2411 or 15, then one dataset 55 per mode)."""
    pyuff = _pyuff()
    path = Path(path)
    if nodes_dataset not in (15, 2411):
        raise SpecError(f"UFF: nodes_dataset={nodes_dataset}, expected 15 or 2411")
    if path.exists():
        path.unlink()
    ids = data.node_ids.astype(int)
    prepare = pyuff.prepare_2411 if nodes_dataset == 2411 else pyuff.prepare_15
    sets = [pyuff.prepare_164(units_code=1, units_description="SI", temp_mode=2, length=1.0, force=1.0,
                              temp=1.0, temp_offset=273.15)]
    sets += [prepare(node_nums=ids, def_cs=np.zeros(ids.size, int), disp_cs=np.zeros(ids.size, int),
                    color=np.zeros(ids.size, int), x=data.node_xyz[:, 0], y=data.node_xyz[:, 1],
                    z=data.node_xyz[:, 2])]
    zeta = np.zeros(data.n_modes) if data.damping_ratio is None else data.damping_ratio
    for k in range(data.n_modes):
        sets.append(pyuff.prepare_55(
            id1="railvib modal data", id2=str(data.labels[k])[:80], id3="NONE", id4="NONE", id5="NONE",
            model_type=1, analysis_type=2, data_ch=2, spec_data_type=8, data_type=2, n_data_per_node=3,
            r1=data.shapes[:, 0, k], r2=data.shapes[:, 1, k], r3=data.shapes[:, 2, k], node_nums=ids,
            load_case=1, mode_n=k + 1, freq=float(data.frequencies_hz[k]), modal_m=1.0,
            modal_damp_vis=float(zeta[k]), modal_damp_his=0.0))
    pyuff.UFF(str(path)).write_sets(sets, mode="add")
    return path


def read_uff(path: str | Path) -> ModalData:
    """Read nodes (2411 or 15) and normal modes (55) from a UFF file into :class:`ModalData`."""
    pyuff = _pyuff()
    path = Path(path)
    if not path.exists():
        raise SpecError(f"UFF: file={str(path)!r} does not exist, expected a universal file")
    sets = pyuff.UFF(str(path)).read_sets()
    sets = [sets] if isinstance(sets, dict) else list(sets)
    nodes = next((s for s in sets if s.get("type") in (2411, 15)), None)
    modes = [s for s in sets if s.get("type") == 55 and int(s.get("analysis_type", 0)) == 2]
    if nodes is None:
        raise SpecError(f"UFF: file={path.name!r} has no nodes dataset, expected one 2411 or 15 dataset")
    if not modes:
        raise SpecError(f"UFF: file={path.name!r} has no normal-mode dataset 55, expected at least one")
    all_ids = np.asarray(nodes["node_nums"]).astype(np.int64)
    xyz_all = np.column_stack([nodes["x"], nodes["y"], nodes["z"]]).astype(float)
    ids = np.asarray(modes[0]["node_nums"]).astype(np.int64)
    where = {int(n): k for k, n in enumerate(all_ids)}
    missing = [int(n) for n in ids if int(n) not in where]
    if missing:
        raise SpecError(f"UFF: dataset 55 nodes {missing[:5]} are not in the nodes dataset, expected all there")
    shapes = np.zeros((ids.size, 3, len(modes)))
    freqs, labels, zeta = [], [], []
    for k, s in enumerate(modes):
        if not np.array_equal(np.asarray(s["node_nums"]).astype(np.int64), ids):
            raise SpecError(f"UFF: mode {k + 1} gives other nodes than mode 1, expected the same nodes")
        for j, key in enumerate(("r1", "r2", "r3")):
            shapes[:, j, k] = np.real(np.asarray(s.get(key, np.zeros(ids.size)), dtype=complex))
        freqs.append(float(s["freq"]))
        zeta.append(float(s.get("modal_damp_vis", 0.0) or 0.0))
        label = str(s.get("id2", "")).strip()
        labels.append(label if label and label != "NONE" else f"mode {k + 1}")
    rows = np.array([where[int(n)] for n in ids], dtype=int)
    zeta_arr = np.asarray(zeta)
    units = next((s for s in sets if s.get("type") == 164), None)
    length, force = (1.0, 1.0) if units is None else (float(units["length"]), float(units["force"]))
    if not (np.isfinite(length) and length > 0 and np.isfinite(force) and force > 0):
        raise SpecError(f"UFF: file={path.name!r} units dataset 164 has length={length}, force={force}, "
                        "expected positive conversion factors")
    return ModalData(np.asarray(freqs), labels, ids, xyz_all[rows] / length,
                     shapes * np.sqrt(force / length) / length, zeta_arr if np.any(zeta_arr > 0) else None)
