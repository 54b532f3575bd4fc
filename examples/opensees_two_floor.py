"""The two-floor partition of seed Sec. 8.3 (Table 8.3 configuration 1) as an OpenSees model.

The numerical substructure of the two-floor frame test: the floor masses less the frame's, the
numerical stiffness K_n = 0.01 K_s of eq. 8.9's condensed frame stiffness and the reference
structure's damping less the frame's. It is written here from the seed's numbers with its own
arithmetic, so that the toolbox's built-in two-floor partition can be checked against it:
``rths-design simulate ... --partition examples/partition_opensees_two_floor.toml
--trust-model-code`` runs it through OpenSees. The loop's x_d and x_m are the built-in partition's
to round-off; x_ref is not, by decision: an OpenSees model's reference structure is the CR step at
the loop's step (declared linear or not), the built-in partition's the exact ZOH solution
(rths_design.simulate.indices; 0.42% of peak apart at 1024 Hz, mostly the held a_g's half-step lag).

Units: lb-s^2/in, lb-s/in, lb/in. The stiffness is three elastic springs between the ground and
the two floor nodes, which reproduce the 2x2 matrix exactly (one of them negative: eq. 8.9 is a
condensed frame, not a shear building).
"""

import numpy as np

KG = 4.4482216152605 / 0.0254                   # kg per lb-s^2/in
FLOORS_KG = (8000.0, 8000.0)                    # Table 8.3 configuration 1
KS = np.array([[79.9e3, -49.7e3], [-49.7e3, 35.7e3]])   # eq. 8.9, lb/in
FRAME_MASS = np.diag([0.18, 0.16])             # the specimen frame's floors, lb-s^2/in
STIFFNESS_RATIO = 0.01                          # K_n = 0.01 K_s


def _rayleigh(M, K, z1, z2):
    """a0 M + a1 K with damping ratios z1, z2 in the first two modes of (M, K)."""
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    a0, a1 = np.linalg.solve(0.5 * np.array([[1 / w[0], w[0]], [1 / w[1], w[1]]]), [z1, z2])
    return a0 * M + a1 * K


def build(ops):
    Mt = np.diag(FLOORS_KG) / KG
    Kn = STIFFNESS_RATIO * KS
    Cn = _rayleigh(Mt, KS + Kn, 0.02, 0.02) - _rayleigh(FRAME_MASS, KS, 0.075, 0.01)
    Mn = Mt - FRAME_MASS
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    ops.node(0, 0.0)
    ops.node(1, 0.0)
    ops.node(2, 0.0)
    ops.fix(0, 1)
    ops.mass(1, float(Mn[0, 0]))
    ops.mass(2, float(Mn[1, 1]))
    springs = ((0, 1, Kn[0, 0] + Kn[0, 1]), (0, 2, Kn[1, 1] + Kn[0, 1]), (1, 2, -Kn[0, 1]))
    for tag, (i, j, k) in enumerate(springs, start=1):
        ops.uniaxialMaterial("Elastic", tag, float(k))
        ops.element("zeroLength", tag, i, j, "-mat", tag, "-dir", 1)
    return {"dofs": [[1, 1], [2, 1]], "interface": [[1, 1], [2, 1]],
            "damping": {"matrix": Cn.tolist()}, "linear": True}
