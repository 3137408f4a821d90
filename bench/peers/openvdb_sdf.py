#!/usr/bin/env python3
"""The signed-distance peer: OpenVDB's wide-band level set from polygons plus a dense copy.

usage: openvdb_sdf.py MESH.bin --band METRES [--runs N] [--field OUT.raw]

MESH.bin, written by garmentsketch-bench (bench_util.cpp, writePeerMesh), little endian:
  uint32 vertex count V, uint32 triangle count T,
  V x 3 float32 positions (metres), T x 3 uint32 vertex indices,
  3 float32 grid origin (the position of node (0, 0, 0)), float32 voxel size,
  3 int32 grid dimensions (nodes along x, y, z).
Node (i, j, k) sits at origin + voxel * (i, j, k), as in garmentsketch's GridSpec.

Each run times what a user of OpenVDB would do to get the same dense field:
FloatGrid.createLevelSetFromPolygons (meshToVolume) with a half width of band / voxel + 1
voxels, so that every node within `band` of the surface is in the narrow band, then copyToArray
into a dense grid. Prints one JSON object: median and all times in ms (after one warm-up) and
the OpenVDB version. --field writes the last dense field as float32, x fastest, for the
bench to measure its accuracy against the same exact samples as garmentsketch's fields.
Needs Debian's python3-openvdb and python3-numpy.
"""
import argparse
import json
import statistics
import sys
import time


def read_mesh(path):
    import numpy as np

    with open(path, "rb") as f:
        data = f.read()
    vertices, triangles = (int(v) for v in np.frombuffer(data, "<u4", 2, 0))
    offset = 8
    points = np.frombuffer(data, "<f4", 3 * vertices, offset).reshape(-1, 3)
    offset += 12 * vertices
    indices = np.frombuffer(data, "<u4", 3 * triangles, offset).reshape(-1, 3)
    offset += 12 * triangles
    grid = np.frombuffer(data, "<f4", 4, offset)
    offset += 16
    dims = [int(v) for v in np.frombuffer(data, "<i4", 3, offset)]
    offset += 12
    if offset != len(data):
        sys.exit(f"{path}: {len(data)} bytes, the header says {offset}")
    return points, indices, [float(v) for v in grid[:3]], float(grid[3]), dims


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh")
    parser.add_argument("--band", type=float, required=True)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--field")
    args = parser.parse_args()
    try:
        import numpy as np
        import pyopenvdb as vdb
    except ImportError as error:
        sys.exit(f"OpenVDB is not available ({error}); install python3-openvdb and python3-numpy")
    points, indices, origin, voxel, dims = read_mesh(args.mesh)
    # OpenVDB's index space: world = origin + voxel * ijk, so index (0, 0, 0) is node (0, 0, 0).
    transform = vdb.createLinearTransform(voxelSize=voxel)
    transform.translate(tuple(origin))
    half_width = args.band / voxel + 1.0
    points = np.ascontiguousarray(points, dtype=np.float32)
    triangles = np.ascontiguousarray(indices, dtype=np.int32)
    times, build, copy = [], [], []
    dense = None
    for run in range(args.runs + 1):
        start = time.perf_counter()
        grid = vdb.FloatGrid.createLevelSetFromPolygons(
            points, triangles=triangles, transform=transform, halfWidth=half_width)
        built = time.perf_counter()
        dense = np.empty((dims[0], dims[1], dims[2]), np.float32)
        grid.copyToArray(dense, ijk=(0, 0, 0))
        end = time.perf_counter()
        if run > 0:
            times.append((end - start) * 1e3)
            build.append((built - start) * 1e3)
            copy.append((end - built) * 1e3)
    if args.field:
        # numpy's C order has k fastest; garmentsketch's fields have x fastest.
        np.ascontiguousarray(dense.transpose(2, 1, 0)).astype("<f4").tofile(args.field)
    print(json.dumps({"median_ms": statistics.median(times), "times_ms": times,
                      "mesh_to_volume_ms": statistics.median(build),
                      "dense_copy_ms": statistics.median(copy),
                      "half_width_voxels": half_width,
                      "openvdb": ".".join(str(v) for v in vdb.LIBRARY_VERSION)}))


if __name__ == "__main__":
    main()
