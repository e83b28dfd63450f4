#!/usr/bin/python3
"""Independent reader of a relrad solution file (.vtp) for tests/io/formats/solution/test_solution_file.cpp.

Reads FILE with VTK's Python bindings (Debian's python3-vtk9, i.e. /usr/bin/python3, the same
reader ParaView uses) and prints one JSON object: the mesh sizes, every cell, point and field
array with its type, component count, tuple count and component names, all field data values,
and the values of selected arrays. Exit code 1 (message on stderr) if VTK reports an error.
"""
import json
import sys

from vtkmodules.vtkCommonCore import vtkCommand, vtkStringArray
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

# Cell arrays printed in full (small per cell) and per-bin arrays printed at a few rows.
FULL_CELL_ARRAYS = ("luminance", "srgb", "material", "surface", "area", "normal")
SAMPLED_ARRAYS = ("radiosity", "reflected", "emission", "reflectance")


def describe(array):
    info = {
        "type": array.GetDataTypeAsString(),
        "components": array.GetNumberOfComponents(),
        "tuples": array.GetNumberOfTuples(),
    }
    names = [array.GetComponentName(c) for c in range(array.GetNumberOfComponents())]
    if any(n is not None for n in names):
        info["component_names"] = names
    return info


def tuples(array, rows):
    n = array.GetNumberOfComponents()
    return {str(r): [array.GetComponent(r, c) for c in range(n)] for r in rows}


def field_values(array):
    if isinstance(array, vtkStringArray):
        return [array.GetValue(i) for i in range(array.GetNumberOfValues())]
    # 64-bit integer arrays come back as Python ints (exact); doubles print in shortest
    # round-trip form.
    return [array.GetValue(i) for i in range(array.GetNumberOfValues())]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: read_solution.py FILE")
    errors = []
    reader = vtkXMLPolyDataReader()
    reader.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: errors.append(event))
    reader.SetFileName(sys.argv[1])
    reader.Update()
    poly = reader.GetOutput()
    if errors or reader.GetErrorCode() != 0 or poly is None:
        sys.exit("VTK could not read " + sys.argv[1])

    out = {
        "points": poly.GetNumberOfPoints(),
        "cells": poly.GetNumberOfCells(),
        "points_type": poly.GetPoints().GetData().GetDataTypeAsString(),
        "cell_sizes": sorted({poly.GetCell(i).GetNumberOfPoints() for i in range(poly.GetNumberOfCells())}),
        "first_point": list(poly.GetPoint(0)),
        "first_triangle": [poly.GetCell(0).GetPointId(k) for k in range(3)],
        "cell_arrays": {}, "point_arrays": {}, "field": {}, "values": {},
    }
    cd, pd, fd = poly.GetCellData(), poly.GetPointData(), poly.GetFieldData()
    last_cell, last_point = poly.GetNumberOfCells() - 1, poly.GetNumberOfPoints() - 1
    for i in range(cd.GetNumberOfArrays()):
        a = cd.GetAbstractArray(i)
        out["cell_arrays"][a.GetName()] = describe(a)
        if a.GetName() in FULL_CELL_ARRAYS:
            out["values"]["cell/" + a.GetName()] = tuples(a, range(a.GetNumberOfTuples()))
        elif a.GetName() in SAMPLED_ARRAYS:
            out["values"]["cell/" + a.GetName()] = tuples(a, (0, last_cell // 2, last_cell))
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetAbstractArray(i)
        out["point_arrays"][a.GetName()] = describe(a)
        out["values"]["point/" + a.GetName()] = tuples(a, (0, last_point))
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetAbstractArray(i)
        entry = describe(a)
        entry["values"] = field_values(a)
        out["field"][a.GetName()] = entry
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
