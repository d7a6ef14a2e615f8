#!/usr/bin/env python3
"""Independent check of `squirm export` files with the VTK library's own XML readers.

    python3 tests/python/check_vtk_export.py FIELDS.vti BODIES.vtp OBSTACLES.vtp SEGMENT.mcap STEP

Reads the three files with vtkXMLImageDataReader / vtkXMLPolyDataReader, checks the grid
against the segment's run configuration (metadata record `squirm`), and compares with the log of
the same step: the slice of the 3-D fields at the /fields/mid_z coordinate (by VTK's own probe
filter, and by averaging the two bracketing layers) equals that message's u, v, w and p, and the
bodies' points equal the /particles and /obstacles positions. Prints "ok: ..."; exit 1 on a
failed check.
"""

import base64
import json
import sys
import tomllib

import numpy
import vtk
from mcap.reader import make_reader
from vtk.util.numpy_support import vtk_to_numpy


def fail(message):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(1)


def require(condition, message):
    if not condition:
        fail(message)


def read(reader_class, path):
    reader = reader_class()
    reader.SetFileName(path)
    reader.Update()
    require(reader.GetErrorCode() == 0, f"{path}: VTK could not read it")
    return reader.GetOutput()


def main():
    fields_path, bodies_path, obstacles_path, segment_path, step = sys.argv[1:6]
    step = int(step)
    config, messages = None, {}
    with open(segment_path, "rb") as stream:
        reader = make_reader(stream)
        for metadata in reader.iter_metadata():
            if metadata.name == "squirm":
                config = tomllib.loads(metadata.metadata["config"])
        for _, channel, message in reader.iter_messages():
            payload = json.loads(message.data)
            if payload["step"] == step:
                messages[channel.topic] = payload
    require(config is not None, "no squirm metadata record")
    cells, length = config["domain"]["cells"], config["domain"]["length"]
    spacing = length[0] / cells[0]

    image = read(vtk.vtkXMLImageDataReader, fields_path)
    require(list(image.GetDimensions()) == cells, f"dimensions {image.GetDimensions()} vs cells {cells}")
    require(list(image.GetSpacing()) == [spacing] * 3, f"spacing {image.GetSpacing()} vs {spacing}")
    require(list(image.GetOrigin()) == [spacing / 2] * 3, f"origin {image.GetOrigin()}")
    point_data = image.GetPointData()
    velocity = vtk_to_numpy(point_data.GetArray("velocity"))
    pressure = vtk_to_numpy(point_data.GetArray("p"))
    solid = vtk_to_numpy(point_data.GetArray("solid"))
    require(velocity.shape == (numpy.prod(cells), 3), f"velocity shape {velocity.shape}")
    require([point_data.GetArray("velocity").GetComponentName(k) for k in range(3)] == ["u", "v", "w"], "component names")
    require(0 < solid.sum() < solid.size, "the solid mask is empty or full")
    time = vtk_to_numpy(image.GetFieldData().GetArray("TimeValue"))[0]
    require(time == messages["/particles"]["time"], f"TimeValue {time}")

    plane = messages["/fields/mid_z"]
    z = plane["coordinate"]
    nx, ny, nz = cells
    sample = {name: numpy.frombuffer(base64.b64decode(plane[name]), dtype="<f8") for name in "uvwp"}
    # Bracketing layers of z and the weight of the upper one (centres at (k + 1/2) dx).
    position = z / spacing - 0.5
    lower = int(numpy.floor(position))
    weight = position - lower
    require(0 <= lower < nz - 1, f"plane at z = {z} is not between two layers")
    grid = {"u": velocity[:, 0], "v": velocity[:, 1], "w": velocity[:, 2], "p": pressure}
    for name, values in grid.items():
        layers = values.reshape(nz, ny, nx)
        blended = ((1.0 - weight) * layers[lower] + weight * layers[lower + 1]).ravel()
        require(numpy.array_equal(blended, sample[name]), f"{name}: the layers around z = {z} differ from /fields/mid_z")
    # VTK's own interpolation (what ParaView's Slice and Probe do), at the sample points.
    points = vtk.vtkPoints()
    for j in range(ny):
        for i in range(nx):
            points.InsertNextPoint((i + 0.5) * spacing, (j + 0.5) * spacing, z)
    probe_input = vtk.vtkPolyData()
    probe_input.SetPoints(points)
    probe = vtk.vtkProbeFilter()
    probe.SetInputData(probe_input)
    probe.SetSourceData(image)
    probe.Update()
    probed = probe.GetOutput().GetPointData()
    require(vtk_to_numpy(probe.GetOutput().GetPointData().GetArray("vtkValidPointMask")).all(), "probe points outside")
    probed_velocity = vtk_to_numpy(probed.GetArray("velocity"))
    scale = max(numpy.abs(sample[name]).max() for name in "uvw")
    for k, name in enumerate("uvw"):
        # Tolerance: round-off of VTK's trilinear weights on values of size `scale`.
        require(numpy.abs(probed_velocity[:, k] - sample[name]).max() <= 1e-12 * scale, f"probed {name} differs")
    probed_pressure = vtk_to_numpy(probed.GetArray("p"))
    require(numpy.abs(probed_pressure - sample["p"]).max() <= 1e-12 * numpy.abs(sample["p"]).max(), "probed p differs")

    bodies = read(vtk.vtkXMLPolyDataReader, bodies_path)
    particles = messages["/particles"]["particles"]
    obstacles = messages["/obstacles"]["obstacles"]
    require(bodies.GetNumberOfPoints() == len(particles) + len(obstacles), "body count")
    require(bodies.GetNumberOfVerts() == bodies.GetNumberOfPoints(), "one vertex per body")
    centres = vtk_to_numpy(bodies.GetPoints().GetData())
    logged = numpy.array([p["position"] for p in particles] + [o["position"] for o in obstacles])
    require(numpy.array_equal(centres, logged), "body positions differ from /particles and /obstacles")
    orientation = vtk_to_numpy(bodies.GetPointData().GetArray("orientation"))
    require(numpy.array_equal(orientation[: len(particles)], [p["orientation"] for p in particles]), "orientations")
    radius = vtk_to_numpy(bodies.GetPointData().GetArray("radius"))
    require((radius[: len(particles)] == config["squirmers"]["radius"]).all(), "squirmer radii")

    surfaces = read(vtk.vtkXMLPolyDataReader, obstacles_path)
    require(surfaces.GetNumberOfPolys() > 2, "obstacle surface polygons")
    bounds = surfaces.GetBounds()
    centre = obstacles[0]["position"]
    require(bounds[0] < centre[0] < bounds[1] and bounds[2] < centre[1] < bounds[3], f"surface bounds {bounds}")
    print(f"ok: {fields_path} {cells} cells, {bodies.GetNumberOfPoints()} bodies, {surfaces.GetNumberOfPolys()} polygons")


if __name__ == "__main__":
    main()
