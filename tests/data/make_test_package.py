#!/usr/bin/env python3
"""Writes the third-party-style test package under packages/acme_gripper_pkg/ (run once; the
outputs are committed). Meshes are in millimetres as CAD exports usually are: an ASCII STL and an
OBJ scaled by the URDF, and a Collada file (Z_UP) whose <unit> says millimetres."""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.join(HERE, "packages", "acme_gripper_pkg")


def box(lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6),
         (3, 0, 4), (3, 4, 7)]
    return v, f


def write_stl_binary(path, v, f):
    with open(path, "wb") as out:
        out.write(b"acme palm, millimetres".ljust(80, b" "))
        out.write(struct.pack("<I", len(f)))
        for a, b, c in f:
            out.write(struct.pack("<3f", 0, 0, 0))
            for i in (a, b, c):
                out.write(struct.pack("<3f", *v[i]))
            out.write(b"\0\0")


def write_obj(path, v, f):
    with open(path, "w") as out:
        out.write("# acme finger, millimetres\no finger\n")
        for p in v:
            out.write("v %g %g %g\n" % p)
        for t in f:
            out.write("f %d %d %d\n" % tuple(i + 1 for i in t))


def write_dae(path, v, f):
    pos = " ".join("%g %g %g" % p for p in v)
    tri = " ".join("%d %d %d" % t for t in f)
    with open(path, "w") as out:
        out.write(f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube" name="cube"><mesh>
      <source id="cube-pos"><float_array id="cube-pos-array" count="{3 * len(v)}">{pos}</float_array>
        <technique_common><accessor source="#cube-pos-array" count="{len(v)}" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="cube-vtx"><input semantic="POSITION" source="#cube-pos"/></vertices>
      <triangles count="{len(f)}"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><p>{tri}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="cube-node">
    <instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""")


def main():
    os.makedirs(os.path.join(PKG, "meshes"), exist_ok=True)
    os.makedirs(os.path.join(PKG, "urdf"), exist_ok=True)
    write_stl_binary(os.path.join(PKG, "meshes", "palm.stl"), *box((-40, -20, -20), (40, 20, 0)))
    write_obj(os.path.join(PKG, "meshes", "finger.obj"), *box((-5, -5, 0), (5, 5, 60)))
    write_dae(os.path.join(PKG, "meshes", "sensor.dae"), *box((-15, -15, 5), (15, 15, 35)))
    with open(os.path.join(PKG, "package.xml"), "w") as out:
        out.write('<?xml version="1.0"?>\n<package format="2">\n  <name>acme_gripper</name>\n  <version>1.0.0</version>\n'
                  '  <description>Test package in the style of a ROS robot description.</description>\n'
                  '  <maintainer email="lab@example.org">GraspLab tests</maintainer>\n  <license>BSD</license>\n</package>\n')


if __name__ == "__main__":
    main()
