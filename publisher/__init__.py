"""heritage-publisher: reality-based 3D scans to a 3D PDF report and an offline WebGL bundle."""

import os

# MeshLab's OpenMP threads (screened Poisson) spin while they wait by default: on a machine whose cores
# are busy with other work, spinning threads take turns with the ones doing it and a multi-threaded
# reconstruction takes many times longer than a single-threaded one. Waiting threads sleep instead
# (read once, when libgomp loads with pymeshlab; a value set by the user wins).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"
