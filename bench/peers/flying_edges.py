#!/usr/bin/env python3
"""The marching-cubes peer: VTK's vtkFlyingEdges3D on a field written by garmentsketch (NRRD).

usage: flying_edges.py FIELD.nrrd --iso VALUE [--runs N]
Prints one JSON object: median and all times in ms (after one warm-up), triangle and point
counts, VTK version and SMP backend. Needs Debian's python3-vtk9 (and numpy).
"""
import argparse
import json
import statistics
import sys
import time


def read_nrrd(path):
    import numpy as np

    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"\n\n")
    if end < 0:
        sys.exit(f"{path}: no blank line ends the NRRD header")
    header = {}
    for line in data[:end].decode("ascii").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        header[key.strip()] = value.strip().lstrip("=").strip()
    if header.get("type") != "float" or header.get("encoding") != "raw":
        sys.exit(f"{path}: only raw float NRRD is read, not {header.get('type')} {header.get('encoding')}")
    sizes = [int(s) for s in header["sizes"].split()]
    origin = [float(v) for v in header["space origin"].strip("()").split(",")]
    first = header["space directions"].split(")")[0].strip("( ")
    voxel = float(first.split(",")[0])
    values = np.frombuffer(data, dtype="<f4", offset=end + 2)
    if values.size != sizes[0] * sizes[1] * sizes[2]:
        sys.exit(f"{path}: {values.size} samples, header says {sizes}")
    return values, sizes, origin, voxel


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("field")
    parser.add_argument("--iso", type=float, default=0.0)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    try:
        import vtk
        from vtk.util import numpy_support
    except ImportError as error:
        sys.exit(f"VTK is not available ({error}); install python3-vtk9")
    values, sizes, origin, voxel = read_nrrd(args.field)
    image = vtk.vtkImageData()
    image.SetDimensions(*sizes)
    image.SetOrigin(*origin)
    image.SetSpacing(voxel, voxel, voxel)
    array = numpy_support.numpy_to_vtk(values, deep=0, array_type=vtk.VTK_FLOAT)
    image.GetPointData().SetScalars(array)
    times = []
    triangles = points = 0
    for run in range(args.runs + 1):
        edges = vtk.vtkFlyingEdges3D()
        edges.SetInputData(image)
        edges.SetValue(0, args.iso)
        edges.ComputeNormalsOn()
        edges.ComputeGradientsOff()
        edges.ComputeScalarsOff()
        start = time.perf_counter()
        edges.Update()
        elapsed = (time.perf_counter() - start) * 1000.0
        output = edges.GetOutput()
        triangles, points = output.GetNumberOfPolys(), output.GetNumberOfPoints()
        if run > 0:
            times.append(elapsed)
    smp = vtk.vtkSMPTools.GetBackend() if hasattr(vtk.vtkSMPTools, "GetBackend") else "unknown"
    print(json.dumps({"median_ms": statistics.median(times), "times_ms": times,
                      "triangles": triangles, "points": points,
                      "vtk": vtk.vtkVersion.GetVTKVersion(), "smp_backend": smp}))


if __name__ == "__main__":
    main()
