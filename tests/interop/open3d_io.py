#!/usr/bin/env python3
"""Drives Open3D for tests/test_interop.cpp.

  open3d_io.py write DIR   writes a small coloured cloud with Open3D in every
                           PCD and PLY encoding it has, into DIR
  open3d_io.py read FILE.. reads each FILE with Open3D

Each cloud file, written or read, gets FILE.o3d.txt beside it: one line per
point as Open3D reads that file, "x y z r g b", colours in 0..255.
"""
import sys

import numpy as np
import open3d as o3d


def dump(path):
    cloud = o3d.io.read_point_cloud(path, remove_nan_points=False, remove_infinite_points=False)
    points = np.asarray(cloud.points)
    colors = np.rint(np.asarray(cloud.colors) * 255.0).astype(int)
    if len(points) == 0 or len(colors) != len(points):
        sys.exit(f"{path}: Open3D read {len(points)} points and {len(colors)} colours")
    with open(path + ".o3d.txt", "w") as out:
        for p, c in zip(points, colors):
            out.write("%.17g %.17g %.17g %d %d %d\n" % (p[0], p[1], p[2], c[0], c[1], c[2]))


def write(folder):
    rng = np.random.RandomState(7)
    n = 300
    points = np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.2, 0.2, n), rng.uniform(0.3, 1.5, n)])
    colors = rng.randint(0, 256, size=(n, 3))
    colors[0] = (200, 1, 30)  # the colour a per-value float rule misreads
    cloud = o3d.geometry.PointCloud()
    cloud.points = o3d.utility.Vector3dVector(points)
    cloud.colors = o3d.utility.Vector3dVector(colors / 255.0)
    for name, ascii_, compressed in [("ascii.pcd", True, False), ("binary.pcd", False, False),
                                     ("compressed.pcd", False, True), ("ascii.ply", True, False),
                                     ("binary.ply", False, False)]:
        path = f"{folder}/open3d-{name}"
        if not o3d.io.write_point_cloud(path, cloud, write_ascii=ascii_, compressed=compressed):
            sys.exit(f"{path}: Open3D could not write it")
        dump(path)


def main():
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    if len(sys.argv) == 3 and sys.argv[1] == "write":
        write(sys.argv[2])
    elif len(sys.argv) >= 3 and sys.argv[1] == "read":
        for path in sys.argv[2:]:
            dump(path)
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
