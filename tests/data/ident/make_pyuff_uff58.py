"""Writes pyuff_frf.uff from the three measured FRFs beside this script (run once by hand).

Source of meas_point_{1,2,3}.txt: github.com/ladisk/pyuff, folder data/, commit 44a12ca
(MIT licence, LICENSE.pyuff beside this file). Accelerance (m/s^2/N), response at node 1,
hammer at nodes 1, 2, 3 (meas_point_1 is the driving point), 0-1000 Hz in 1 Hz steps; line 0
(0 Hz) is not meaningful. Written the way the pyuff README does: dataset 58, func_type 4
(FRF), rsp_node 1, ref_node 1..3, direction 1, ordinate acceleration over force.
"""

from pathlib import Path

import numpy as np
import pyuff

here = Path(__file__).parent
freq = np.arange(1001, dtype=float)
out = here / "pyuff_frf.uff"
out.unlink(missing_ok=True)
sets = []
for i in range(3):
    data = np.genfromtxt(here / f"meas_point_{i + 1}.txt", dtype=complex)
    sets.append(pyuff.prepare_58(
        func_type=4, rsp_node=1, rsp_dir=1, ref_node=i + 1, ref_dir=1, data=data, x=freq,
        id1="id1", rsp_ent_name="name", ref_ent_name="name", abscissa_spacing=1,
        abscissa_spec_data_type=18, ordinate_spec_data_type=12, orddenom_spec_data_type=13,
        binary=0))
pyuff.UFF(str(out)).write_sets(sets, mode="add")
