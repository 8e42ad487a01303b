"""Finite-element carbody models and their reduction to modal data.

Modules, one concept each:

- :mod:`railvib.fe.model` -- :class:`FEModel` (sparse K, M on nodes) and its free-free modes.
- :mod:`railvib.fe.beam` -- Euler-Bernoulli / Timoshenko beam with varying properties.
- :mod:`railvib.fe.shell_element` -- a flat 4-node shell element (MITC4 plate + membrane + drilling).
- :mod:`railvib.fe.shell` -- a parametric box-section shell carbody, meshed and assembled.
- :mod:`railvib.fe.mode_labels` -- mode families from shapes (vertical/lateral bending, torsion, ...).
- :mod:`railvib.fe.reduction` -- Guyan and Craig-Bampton reduction to interface nodes; Table-2 comparison.
- :mod:`railvib.fe.modal_data` -- :class:`ModalData`, the result the vehicle model consumes, NPZ/HDF5 I/O.
- :mod:`railvib.fe.basis` -- :func:`modal_basis`: ModalData -> the core's flexible-body ModalBasis.
- :mod:`railvib.fe.uff` -- UFF 15/2411 + 55 import/export of modal data (pyuff, optional).
- :mod:`railvib.fe.nastran` -- Nastran OP4 (ASCII/binary) matrices and BDF GRIDs -> ModalData, and back.
- :mod:`railvib.fe.carbody_file` -- the carbody TOML file (shell or beam, interface) and its reduction.
- :mod:`railvib.fe.vehicle_modes` -- ``carbody.modes`` sources for the vertical vehicle model.
"""
