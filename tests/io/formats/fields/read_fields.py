#!/usr/bin/python3
"""Independent reader of relrad's observer files for tests/io/cli/test_fly.cpp.

Reads a .vtp (fields or apparent mesh) or a .pvd collection with VTK's Python bindings
(Debian's python3-vtk9, i.e. /usr/bin/python3: the readers ParaView uses) and prints one JSON
object. For a .vtp: points (x, y, z each), triangles (point ids), every point and cell array in
full (a list of tuples, with its component names) and the field data. For a .pvd: the time steps and, per step, the
number of cells of the dataset VTK loads for it. Exit code 1 if VTK reports an error.
"""
import json
import math
import sys

from vtkmodules.vtkCommonCore import vtkCommand, vtkStringArray
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def values(array):
    n = array.GetNumberOfComponents()
    out = []
    for t in range(array.GetNumberOfTuples()):
        row = [array.GetComponent(t, c) for c in range(n)]
        # JSON has no NaN: write it as null.
        out.append([None if isinstance(x, float) and math.isnan(x) else x for x in row])
    return out


def read_vtp(name):
    errors = []
    reader = vtkXMLPolyDataReader()
    reader.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: errors.append(event))
    reader.SetFileName(name)
    reader.Update()
    poly = reader.GetOutput()
    if errors or reader.GetErrorCode() != 0 or poly is None:
        sys.exit("VTK could not read " + name)
    points = poly.GetPoints()
    out = {
        "points": [list(points.GetPoint(i)) for i in range(poly.GetNumberOfPoints())],
        "triangles": [],
        "point_data": {},
        "cell_data": {},
        "field_data": {},
    }
    for c in range(poly.GetNumberOfCells()):
        ids = poly.GetCell(c).GetPointIds()
        out["triangles"].append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    for where, data in (("point_data", poly.GetPointData()), ("cell_data", poly.GetCellData())):
        for i in range(data.GetNumberOfArrays()):
            array = data.GetArray(i)
            out[where][array.GetName()] = {
                "type": array.GetDataTypeAsString(), "values": values(array),
                "component_names": [array.GetComponentName(c) or ""
                                    for c in range(array.GetNumberOfComponents())]}
    fd = poly.GetFieldData()
    for i in range(fd.GetNumberOfArrays()):
        array = fd.GetAbstractArray(i)
        if isinstance(array, vtkStringArray):
            out["field_data"][array.GetName()] = [array.GetValue(k)
                                                  for k in range(array.GetNumberOfValues())]
        else:
            out["field_data"][array.GetName()] = [array.GetValue(k)
                                                  for k in range(array.GetNumberOfValues())]
    return out


def read_pvd(name):
    import os
    import xml.etree.ElementTree as ET
    root = ET.parse(name).getroot()
    steps = []
    for ds in root.iter("DataSet"):
        file = os.path.join(os.path.dirname(name), ds.get("file"))
        steps.append({"timestep": float(ds.get("timestep")), "file": ds.get("file"),
                      "cells": len(read_vtp(file)["triangles"])})
    return {"steps": steps}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: read_fields.py FILE.vtp|FILE.pvd")
    name = sys.argv[1]
    print(json.dumps(read_pvd(name) if name.endswith(".pvd") else read_vtp(name)))


if __name__ == "__main__":
    main()
