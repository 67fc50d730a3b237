"""Static analysis from Python: the reference hexarotor of docs/model.md section 9.

python examples/analyze_hexa.py
"""

import gtmr_core
import numpy as np

p = gtmr_core.make_gtmr(6, np.radians(35), np.radians(10))  # normalised: l = c_f = u_max = 1, TWR = 2
r = gtmr_core.analyze(p, failures=1)
for name in gtmr_core.METRICS:
    info = gtmr_core.metric_info(name)
    value = getattr(r, name)
    if info.is_angle and value is not None:
        print(f"{name:18s} {np.degrees(value):12.6f} deg")
    else:
        print(f"{name:18s} {value!s:>12} {info.unit}")

z0 = r.z0  # the exact zero-moment force polytope
print("Z0 vertices [N]:\n", np.round(z0.vertices, 4))
print("facet normals and offsets (A f <= b):\n", np.round(np.column_stack([z0.A, z0.b]), 4))
