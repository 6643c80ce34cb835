"""What an HDF5 file holds, for comparing two: every dataset's values and every attribute, by
path (not the bytes: HDF5 stamps objects with their creation times)."""
import h5py
import numpy as np


def differences(a_path, b_path) -> list:
    """The paths of the objects and attributes that differ between two files ([] when none)."""
    out = []
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        names_a, names_b = [], []
        a.visit(names_a.append)
        b.visit(names_b.append)
        if sorted(names_a) != sorted(names_b):
            out.append(f"objects: {sorted(set(names_a) ^ set(names_b))}")
        for name in ["/"] + [n for n in names_a if n in b]:
            x, y = a[name], b[name]
            if set(x.attrs) != set(y.attrs):
                out.append(f"{name}: attribute names")
            out += [f"{name}@{k}" for k in x.attrs if k in y.attrs
                    and not np.array_equal(np.asarray(x.attrs[k]), np.asarray(y.attrs[k]))]
            if isinstance(x, h5py.Dataset) and not same_values(x, y):
                out.append(name)
    return out


def same_values(x, y, rows=1 << 20) -> bool:
    """Two datasets' values, compared a slice of rows at a time (files of several GB)."""
    if x.shape != y.shape or x.dtype != y.dtype:
        return False
    if x.ndim == 0:
        return np.array_equal(x[()], y[()])
    return all(np.array_equal(x[i:i + rows], y[i:i + rows]) for i in range(0, x.shape[0], rows))
