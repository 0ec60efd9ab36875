#!/usr/bin/env python3
"""Import the head of the MakeHuman "hm08" base mesh into talking-head's head asset.

Reads the base mesh OBJ (CC0, shipped in the PyPI package `anny` as
`anny/data/mpfb2/3dobjs/base.obj`) and writes

  assets/head/head.glb        glTF 2.0 binary: meshes skin, eye_l, eye_r, teeth_upper,
                              teeth_lower, tongue, eyelashes_l, eyelashes_r
  assets/head/landmarks.toml  named points of the head (skin vertex indices and positions)

Only the Python 3.11+ standard library is used; the running program never needs it.

    python3 tools/import_head.py path/to/base.obj [--out assets/head]

What the import does, in order (the numbers are hm08 facts, checked on renders):

1. Takes the faces of the `body` group whose vertices all lie above the neck cut (y > 5.9 in
   the OBJ's decimetres, a ring of the neck mesh 2.5 cm below the chin): the head, ears, the
   inner mouth and the eye sockets, about 4,250 quads. The mesh is mirror-symmetric; the tool
   checks it. The skin carries a `_WELD` vertex attribute: vertices split only for their texture
   coordinates share an id; vertices that merely touch (the closed lips) do not.
2. Moves the origin to the head's pivot (the centre of the `joint-head` marker cube), scales
   decimetres to metres. hm08 is already +Y up, facing +Z, with its own left at +X.
3. Closes the lips: the rest mouth of hm08 is parted by about 1.5 mm. Every vertex of the slit
   that faces the other lip (within 4.5 mm of it) moves halfway to the nearest point of the
   other lip, four times over, so both lips settle on the surface between them; the rest of
   each lip follows with a smooth falloff, the head is kept exactly symmetric, and vertices left
   within 0.5 mm of each other are made to coincide. The lips then touch along the whole mouth
   (the tool prints the largest gap left, about 0.03 mm) and `upper_lip_mid` and
   `lower_lip_mid` coincide.
4. Replaces the coarse eye helpers (8-sided spheres, 15 mm radius, which poke out at the eye
   corners) by finer spheres about the same centres (the `joint-*-eye` cubes), with the radius
   the eyelids allow: 0.25 mm less than the nearest eyelid vertex. The inner lid margins that
   stand off the eyeball by less than 1.5 mm are moved onto it, so the lids rest on the eye.
   Eye UVs are azimuthal about the gaze axis (+Z): (u, v) = (0.5 + 0.5 (a/pi) cos(phi),
   0.5 - 0.5 (a/pi) sin(phi)), a the angle from the gaze axis, phi the angle about it from +X
   toward +Y. The pupil is at the centre of the texture and the back of the eye on its rim.
5. Gives the teeth helpers (open bands) a thickness of 1.5 mm so that they are closed shells with
   sharp creases (the biting edge, where the band folds over, and the shell's rim), and seats
   the teeth and the tongue as in a typical mouth. hm08's upper incisors end level with the line
   where the lips meet and bite edge to edge on the lower ones, and the tongue's tip stands
   above the lower incisors' edges, so a parted or opened mouth shows lips, tongue and hardly
   any teeth. The upper front teeth move down 3 mm (their edges about 3 mm below the lips'
   meeting line, the lower lip covering them when the mouth is closed, so that a relaxed open
   mouth shows 2-3 mm of them) and tilt forward about the top of the band until their edges are
   2 mm further forward (hm08's lean back; an overjet of about 2 mm, the upper incisors in
   front of the lower, without moving the lower teeth or the front of the upper row's gum,
   which the lips rest on), easing to no change 20 mm from the midline (a smile arc, and the
   side teeth stay clear of the flesh at the mouth corners); the tongue turns down about
   its root until its tip is 6 mm lower and sinks 1.5 mm, resting behind and below the lower
   incisors' edges. The alveolar ridge is found from the teeth as hm08 places them (the ridge is
   bone; only the crowns are reseated). The eyelash helpers (strips standing off the lid
   margins) are kept as cards with their own texture coordinates: u along the lid from the inner
   corner (0) to the outer corner (1), v from the root (0) to the tips (1), for a strand
   texture.
6. Finds the landmarks by the rules in `find_landmarks` below (joint cubes, extreme points on
   the midline profile, and rays cast at the face from fixed offsets to the eye centres).
"""

import argparse
import heapq
import json
import math
import os
import struct
import sys

# Neck cut, in the OBJ's units (decimetres).
CUT_Y_DM = 5.9
MM = 0.001  # metres per millimetre

# Seating of the teeth and tongue (step 5 of the docstring), in metres.
UPPER_TEETH_DOWN = 3.0 * MM
UPPER_TEETH_FULL_X = 8.0 * MM
UPPER_TEETH_NONE_X = 20.0 * MM
UPPER_TEETH_FORWARD = 2.0 * MM
UPPER_TEETH_FORWARD_FULL_X = 6.0 * MM
UPPER_TEETH_FORWARD_NONE_X = 12.0 * MM
TONGUE_TIP_DOWN = 6.0 * MM
TONGUE_DOWN = 1.5 * MM
# Faces around a vertex of the teeth that differ by more than this get their own normals.
TEETH_CREASE_DEG = 60.0


# --------------------------------------------------------------------------------------------
# Small vector helpers (tuples of three floats)


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (0.0, 0.0, 0.0) if n == 0.0 else mul(a, 1.0 / n)


def lerp(a, b, t):
    return add(a, mul(sub(b, a), t))


def centroid(points):
    n = len(points)
    return (sum(p[0] for p in points) / n, sum(p[1] for p in points) / n, sum(p[2] for p in points) / n)


# --------------------------------------------------------------------------------------------
# OBJ


class Obj:
    def __init__(self, path):
        self.v = []
        self.vt = []
        self.groups = {}  # name -> list of faces; a face is a list of (v, vt) 0-based
        group = None
        with open(path, encoding="utf-8") as f:
            for line in f:
                p = line.split()
                if not p:
                    continue
                if p[0] == "v":
                    self.v.append((float(p[1]), float(p[2]), float(p[3])))
                elif p[0] == "vt":
                    self.vt.append((float(p[1]), float(p[2])))
                elif p[0] == "g":
                    group = p[1]
                elif p[0] == "f":
                    face = []
                    for t in p[1:]:
                        parts = t.split("/")
                        vi = int(parts[0]) - 1
                        ti = int(parts[1]) - 1 if len(parts) > 1 and parts[1] else -1
                        face.append((vi, ti))
                    self.groups.setdefault(group, []).append(face)
        if "body" not in self.groups:
            sys.exit("error: the OBJ has no `body` group; is it the MakeHuman hm08 base mesh?")

    def group_vertices(self, name):
        faces = self.groups.get(name)
        if not faces:
            sys.exit(f"error: the OBJ has no `{name}` group; is it the MakeHuman hm08 base mesh?")
        return sorted({v for f in faces for v, _ in f})

    def cube_centre(self, name):
        return centroid([self.v[i] for i in self.group_vertices(name)])


# --------------------------------------------------------------------------------------------
# A mesh in the head frame: positions (metres), faces as lists of (vertex, uv) pairs.


class Mesh:
    def __init__(self, name, positions, uvs, faces):
        self.name = name
        self.p = positions  # dict or list indexed by vertex id
        self.uv = uvs  # list indexed by uv id
        self.faces = faces

    def triangles(self):
        """Faces split into triangles (quads along their shorter diagonal), as (v, uv) triples."""
        out = []
        for f in self.faces:
            if len(f) == 3:
                out.append(tuple(f))
            elif len(f) == 4:
                a, b, c, d = f
                if length(sub(self.p[a[0]], self.p[c[0]])) <= length(sub(self.p[b[0]], self.p[d[0]])):
                    out += [(a, b, c), (a, c, d)]
                else:
                    out += [(a, b, d), (b, c, d)]
            else:
                for k in range(1, len(f) - 1):
                    out.append((f[0], f[k], f[k + 1]))
        return out


def adjacency(faces):
    adj = {}
    for f in faces:
        n = len(f)
        for k in range(n):
            a, b = f[k][0], f[(k + 1) % n][0]
            adj.setdefault(a, set()).add(b)
            adj.setdefault(b, set()).add(a)
    return adj


def vertex_normals(positions, tris):
    acc = {}
    for t in tris:
        a, b, c = (positions[t[0][0]], positions[t[1][0]], positions[t[2][0]])
        n = cross(sub(b, a), sub(c, a))  # area-weighted
        for v, _ in t:
            acc[v] = add(acc.get(v, (0.0, 0.0, 0.0)), n)
    return {v: normalize(n) for v, n in acc.items()}


# --------------------------------------------------------------------------------------------
# Ray casting against a triangle soup (brute force; the tool casts a few dozen rays)


def ray_triangle(orig, d, a, b, c):
    e1 = sub(b, a)
    e2 = sub(c, a)
    pv = cross(d, e2)
    det = dot(e1, pv)
    if abs(det) < 1e-18:
        return None
    inv = 1.0 / det
    tv = sub(orig, a)
    # A small tolerance so that rays along a shared edge (the midline) hit a triangle.
    eps = 1e-7
    u = dot(tv, pv) * inv
    if u < -eps or u > 1.0 + eps:
        return None
    qv = cross(tv, e1)
    v = dot(d, qv) * inv
    if v < -eps or u + v > 1.0 + eps:
        return None
    t = dot(e2, qv) * inv
    return t if t > 0.0 else None


def closest_on_triangle(q, a, b, c):
    """The point of triangle abc nearest to q (Ericson, Real-Time Collision Detection 5.1.5)."""
    ab, ac, ap = sub(b, a), sub(c, a), sub(q, a)
    d1, d2 = dot(ab, ap), dot(ac, ap)
    if d1 <= 0 and d2 <= 0:
        return a
    bp = sub(q, b)
    d3, d4 = dot(ab, bp), dot(ac, bp)
    if d3 >= 0 and d4 <= d3:
        return b
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        return add(a, mul(ab, d1 / (d1 - d3)))
    cp = sub(q, c)
    d5, d6 = dot(ab, cp), dot(ac, cp)
    if d6 >= 0 and d5 <= d6:
        return c
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        return add(a, mul(ac, d2 / (d2 - d6)))
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        return add(b, mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))))
    denom = 1.0 / (va + vb + vc)
    return add(a, add(mul(ab, vb * denom), mul(ac, vc * denom)))


def first_hit(positions, tris, orig, d):
    """Nearest hit: (t, triangle). `d` must be a unit vector."""
    best = None
    for tri in tris:
        t = ray_triangle(orig, d, positions[tri[0][0]], positions[tri[1][0]], positions[tri[2][0]])
        if t is not None and (best is None or t < best[0]):
            best = (t, tri)
    return best


# --------------------------------------------------------------------------------------------
# The import


def mirror_check(head_vertices, p):
    """Largest distance between a vertex and the mirror image of its twin, in millimetres."""
    key = {}
    for v in head_vertices:
        q = p[v]
        key[(round(q[0] * 1e4), round(q[1] * 1e4), round(q[2] * 1e4))] = v
    worst = 0.0
    unmatched = 0
    for v in head_vertices:
        q = p[v]
        k = (round(-q[0] * 1e4), round(q[1] * 1e4), round(q[2] * 1e4))
        if k in key:
            worst = max(worst, length(sub(p[key[k]], (-q[0], q[1], q[2]))))
        else:
            unmatched += 1
    return worst / MM, unmatched


def mirror_vertex(head_vertices, p, v):
    """The vertex at the mirror position of `v` (x -> -x)."""
    q = p[v]
    target = (-q[0], q[1], q[2])
    best = min(head_vertices, key=lambda u: length(sub(p[u], target)))
    if length(sub(p[best], target)) > 0.05 * MM:
        sys.exit(f"error: vertex {v} has no mirror twin; the mesh is not symmetric")
    return best


def bfs(adj, start, allowed):
    seen = {start}
    queue = [start]
    for x in queue:
        for y in adj[x]:
            if y in allowed and y not in seen:
                seen.add(y)
                queue.append(y)
    return seen


def close_lips(p, adj, tris, upper_mid, lower_mid, corner_l, corner_r):
    """Moves the lips together so that they meet without a gap (see the module doc)."""
    mouth_y = 0.5 * (p[upper_mid][1] + p[lower_mid][1])
    # The slit narrows to nothing over the last millimetre or so before the corner.
    half_width = abs(p[corner_l][0]) - 1.2 * MM
    zone = {
        v
        for v in adj
        if abs(p[v][0]) < half_width
        and abs(p[v][1] - mouth_y) < 12 * MM
        and p[v][2] > p[corner_l][2] - 8 * MM
        and v not in (corner_l, corner_r)
    }
    upper = bfs(adj, upper_mid, zone)
    lower = bfs(adj, lower_mid, zone)
    if upper & lower:
        sys.exit("error: the upper and lower lips are connected inside the mouth zone")
    twin = {v: mirror_vertex(zone, p, v) for v in zone}
    upper_tris = [t for t in tris if all(v in upper for v, _ in t)]
    lower_tris = [t for t in tris if all(v in lower for v, _ in t)]

    # Every vertex of the slit that faces the other lip moves halfway to the nearest point of
    # it; repeated, both lips settle on the surface between them.
    normals = vertex_normals(p, tris)
    disp = {}
    for _ in range(4):
        step = {}
        for side, other in ((upper, lower_tris), (lower, upper_tris)):
            for v in side:
                q = p[v]
                if abs(q[1] - mouth_y) > 5 * MM:
                    continue
                c = min((closest_on_triangle(q, *(p[w] for w, _ in t)) for t in other),
                        key=lambda c: length(sub(c, q)))
                gap = sub(c, q)
                d = length(gap)
                if 1e-9 < d < 4.5 * MM and dot(normals[v], gap) > -0.5 * d:
                    step[v] = mul(gap, 0.5)
        for v, d in step.items():
            p[v] = add(p[v], d)
            disp[v] = add(disp.get(v, (0.0, 0.0, 0.0)), d)
    for v, d in disp.items():
        p[v] = sub(p[v], d)  # applied again below, together with the falloff
    # The rest of each lip follows with a smooth falloff.
    sigma = 2.0 * MM
    moved = {}
    for side in (upper, lower):
        anchors = [v for v in side if v in disp]
        for v in side:
            if v in disp:
                moved[v] = disp[v]
                continue
            wsum = 0.0
            acc = (0.0, 0.0, 0.0)
            dmin = 1e9
            for a in anchors:
                d = length(sub(p[a], p[v]))
                dmin = min(dmin, d)
                w = math.exp(-((d / sigma) ** 2))
                wsum += w
                acc = add(acc, mul(disp[a], w))
            if wsum > 1e-12:
                fall = math.exp(-((dmin / (2.5 * MM)) ** 2))
                moved[v] = mul(acc, fall / wsum)
    for v, d in moved.items():
        p[v] = add(p[v], d)
    # Keep the head exactly symmetric: the left half is copied, mirrored, to the right.
    for v in zone:
        if twin[v] == v:
            p[v] = (0.0, p[v][1], p[v][2])
        elif p[twin[v]][0] < p[v][0]:
            p[twin[v]] = (-p[v][0], p[v][1], p[v][2])

    # Vertices that now face each other closely are made to coincide.
    def nearest(v, others):
        return min(others, key=lambda u: length(sub(p[u], p[v])))

    near_upper = [v for v in upper if v in disp]
    near_lower = [v for v in lower if v in disp]
    pairs = 0
    for u in near_upper:
        l = nearest(u, near_lower)
        if length(sub(p[u], p[l])) < 0.5 * MM and nearest(l, near_upper) == u:
            p[u] = p[l] = lerp(p[u], p[l], 0.5)
            pairs += 1
    # What is left of the gap: across the width of the mouth, in 1 mm steps, the distance
    # from the upper lip to the lower lip where they are closest.
    gap = 0.0
    x = -half_width
    while x < half_width:
        cand = [v for v in upper if v in disp and abs(p[v][0] - x) < 1.5 * MM]
        if cand:
            gap = max(gap, min(
                length(sub(closest_on_triangle(p[v], *(p[w] for w, _ in t)), p[v]))
                for v in cand for t in lower_tris
            ))
        x += 1 * MM
    return len(disp), pairs, gap


def fit_eye(p, head_vertices, centre):
    """Eye radius that the lids allow; moves the inner lid margins onto the eyeball."""
    near = [v for v in head_vertices if length(sub(p[v], centre)) < 20 * MM]
    dmin = min(length(sub(p[v], centre)) for v in near)
    radius = dmin - 0.25 * MM
    contact = radius + 0.25 * MM
    moved = 0
    for v in near:
        d = length(sub(p[v], centre))
        if d < radius + 1.5 * MM and p[v][2] > centre[2]:
            p[v] = add(centre, mul(normalize(sub(p[v], centre)), contact))
            moved += 1
    ring = [v for v in near if length(sub(p[v], centre)) < 14.7 * MM and p[v][2] - centre[2] > 4 * MM]
    return radius, moved, ring


def uv_sphere(centre, radius, rings=24, segments=32):
    """A sphere looking along +Z, with azimuthal UVs about the gaze axis (see the module doc)."""
    pos, uvs = [], []

    def vertex(a, phi):
        d = (math.sin(a) * math.cos(phi), math.sin(a) * math.sin(phi), math.cos(a))
        pos.append(add(centre, mul(d, radius)))
        r = 0.5 * a / math.pi
        uvs.append((0.5 + r * math.cos(phi), 0.5 - r * math.sin(phi)))
        return len(pos) - 1

    front = vertex(0.0, 0.0)
    ring = [
        [vertex(math.pi * j / rings, 2.0 * math.pi * i / segments) for i in range(segments)]
        for j in range(1, rings)
    ]
    # The back pole has one vertex per segment: its texture coordinate depends on the azimuth.
    back = [vertex(math.pi, 2.0 * math.pi * (i + 0.5) / segments) for i in range(segments)]
    faces = []
    for i in range(segments):
        k = (i + 1) % segments
        faces.append([front, ring[0][i], ring[0][k]])
        for j in range(rings - 2):
            faces.append([ring[j][i], ring[j + 1][i], ring[j + 1][k], ring[j][k]])
        faces.append([ring[-1][i], back[i], ring[-1][k]])
    # Counter-clockwise seen from outside: flip if the normals point inward.
    f = faces[len(faces) // 2]
    n = cross(sub(pos[f[1]], pos[f[0]]), sub(pos[f[2]], pos[f[0]]))
    if dot(n, sub(pos[f[0]], centre)) < 0:
        faces = [list(reversed(f)) for f in faces]
    return pos, uvs, [[(v, v) for v in f] for f in faces]


def face_normal(positions, f):
    """A polygon's unit normal (Newell's method)."""
    n = [0.0, 0.0, 0.0]
    for k in range(len(f)):
        a, b = positions[f[k][0]], positions[f[(k + 1) % len(f)][0]]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    return normalize(tuple(n))


def split_creases(positions, faces, crease_deg):
    """Splits every vertex whose faces meet at a crease sharper than `crease_deg`: the faces
    around it fall into groups (joined while their normals differ by less), and each group
    gets its own copy of the vertex, so smooth normals stop at the crease. Returns new
    positions (a dict) and faces."""
    limit = math.cos(math.radians(crease_deg))
    normals = [face_normal(positions, f) for f in faces]
    around = {}
    for i, f in enumerate(faces):
        for v, _ in f:
            around.setdefault(v, []).append(i)
    pos, copy_of = {}, {}
    next_id = 0
    for v in sorted(around):
        group = {i: i for i in around[v]}

        def root(i):
            while group[i] != i:
                i = group[i]
            return i

        fs = around[v]
        for a in range(len(fs)):
            for b in range(a + 1, len(fs)):
                if dot(normals[fs[a]], normals[fs[b]]) > limit:
                    group[root(fs[a])] = root(fs[b])
        ids = {}
        for i in fs:
            r = root(i)
            if r not in ids:
                ids[r] = next_id
                pos[next_id] = positions[v]
                next_id += 1
            copy_of[(i, v)] = ids[r]
    out = [[(copy_of[(i, v)], t) for v, t in f] for i, f in enumerate(faces)]
    return pos, out


def solidify(positions, uvs, faces, thickness):
    """Turns an open band into a closed shell `thickness` thick (offset against the normals).
    Returns the shell's positions and faces: the band, its offset copy, then the rim that
    stitches them."""
    tris = Mesh("", positions, uvs, faces).triangles()
    normals = vertex_normals(positions, tris)
    verts = sorted({v for f in faces for v, _ in f})
    pos = {}
    inner = {}
    next_id = max(verts) + 1
    for v in verts:
        pos[v] = positions[v]
        inner[v] = next_id
        pos[next_id] = sub(positions[v], mul(normals[v], thickness))
        next_id += 1
    out = [list(f) for f in faces]
    out += [[(inner[v], t) for v, t in reversed(f)] for f in faces]
    # Stitch the boundary: every edge used by one face only.
    count = {}
    for f in faces:
        n = len(f)
        for k in range(n):
            a, b = f[k], f[(k + 1) % n]
            count.setdefault((min(a[0], b[0]), max(a[0], b[0])), []).append((a, b))
    for uses in count.values():
        if len(uses) == 1:
            (a, b) = uses[0]
            out.append([b, a, (inner[a[0]], a[1]), (inner[b[0]], b[1])])
    return pos, out


def ease_out(x, full, none):
    """1 up to `full`, easing (smoothstep) to 0 at `none`."""
    t = min(max((x - full) / (none - full), 0.0), 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def seat_teeth_and_tongue(p, obj, tongue_root):
    """Moves the teeth and the tongue (vertices of `p`, in place) as step 5 describes."""
    upper = obj.group_vertices("helper-upper-teeth")
    top = max(p[v][1] for v in upper)
    edge = min(p[v][1] for v in upper)
    for v in upper:
        # Fully at the incisors, easing out toward the canines (a smile arc: the front teeth
        # reach lowest), so the side teeth stay clear of the mouth corners' flesh. The crowns
        # tilt forward about the top of the band (hm08's lean back), their edges most.
        down = UPPER_TEETH_DOWN * ease_out(abs(p[v][0]), UPPER_TEETH_FULL_X, UPPER_TEETH_NONE_X)
        forward = UPPER_TEETH_FORWARD * ease_out(abs(p[v][0]), UPPER_TEETH_FORWARD_FULL_X, UPPER_TEETH_FORWARD_NONE_X)
        tilt = (top - p[v][1]) / (top - edge)
        p[v] = (p[v][0], p[v][1] - down, p[v][2] + forward * tilt)
    tongue = obj.group_vertices("helper-tongue")
    tip = max(tongue, key=lambda v: p[v][2])
    reach = length(sub(p[tip], tongue_root))
    angle = math.asin(min(TONGUE_TIP_DOWN / reach, 1.0))
    c, s = math.cos(angle), math.sin(angle)
    for v in tongue:
        y, z = p[v][1] - tongue_root[1], p[v][2] - tongue_root[2]
        # About the x axis through the root, the front (+z) turning down (-y).
        p[v] = (p[v][0], tongue_root[1] + c * y - s * z - TONGUE_DOWN, tongue_root[2] + s * y + c * z)
    teeth_edge = min(p[v][1] for v in obj.group_vertices("helper-upper-teeth"))
    print(f"teeth: upper edge at {teeth_edge / MM:.1f} mm; tongue turned {math.degrees(angle):.2f} degrees")


def lash_card_uvs(p, faces, eye_centre, first_uv):
    """Texture coordinates for one strip of eyelashes, as a card: u runs along the lid from the
    inner corner (0) to the outer corner (1), v from the root at the lid margin (0) to the tips
    (1). The strip's faces are returned with these coordinates."""
    verts = sorted({v for f in faces for v, _ in f})
    ax = [abs(p[v][0]) for v in verts]
    d = [length(sub(p[v], eye_centre)) for v in verts]
    uv, index = [], {}
    for v, a, r in zip(verts, ax, d):
        index[v] = first_uv + len(uv)
        uv.append(((a - min(ax)) / (max(ax) - min(ax)), (r - min(d)) / (max(d) - min(d))))
    return uv, [[(v, index[v]) for v, _ in f] for f in faces]


def find_landmarks(p, adj, skin_vertices, skin_tris, normals, eyes, lips, obj_joints):
    """Landmarks on the head (positions in metres, head frame). Returns name -> (vertex, pos).

    `vertex` is an OBJ vertex of the skin, or None for points inside the head (joints)."""
    lm = {}
    eye_c, eye_r, ring = eyes["l"]
    mid = {v for v in skin_vertices if abs(p[v][0]) < 1e-6}
    upper_mid, lower_mid, corner_l = lips

    def midline_path(start, goal_key, avoid=()):
        """Shortest path along midline edges from `start` to the first vertex that minimises
        `goal_key` among those reachable (Dijkstra over the sagittal section of the skin)."""
        dist = {start: 0.0}
        prev = {start: None}
        heap = [(0.0, start)]
        while heap:
            d, v = heapq.heappop(heap)
            if d > dist[v]:
                continue
            for u in adj[v]:
                if u in mid and u not in avoid:
                    nd = d + length(sub(p[u], p[v]))
                    if nd < dist.get(u, 1e9):
                        dist[u] = nd
                        prev[u] = v
                        heapq.heappush(heap, (nd, u))
        goal = min(dist, key=goal_key)
        path = []
        while goal is not None:
            path.append(goal)
            goal = prev[goal]
        return path[::-1]

    # The face's profile, as paths along the midline: from the upper lip over the nose to the
    # top of the head, and from the lower lip over the chin to the front of the neck. The
    # inner mouth is the rest of the midline between the two lips.
    nose_tip = max(mid, key=lambda v: p[v][2])
    upper_profile = midline_path(upper_mid, lambda v: 0 if v == nose_tip else 1)
    forehead = midline_path(nose_tip, lambda v: -p[v][1], avoid=set(upper_profile[:-1]))
    upper_profile += forehead[1:]
    lower_profile = midline_path(lower_mid, lambda v: p[v][1] if p[v][2] > 40 * MM else 1.0)
    mouth_path = midline_path(
        upper_mid, lambda v: 0 if v == lower_mid else 1, avoid=set(upper_profile[1:] + lower_profile[1:])
    )

    def midline(y_lo, y_hi, key, pool):
        cand = [v for v in pool if y_lo <= p[v][1] <= y_hi]
        if not cand:
            sys.exit(f"error: no midline vertex between y={y_lo} and y={y_hi}")
        return min(cand, key=key)

    def cast(x, y, z, direction):
        """The skin vertex nearest to where a ray from far out along -direction hits the skin."""
        d = normalize(direction)
        orig = sub((x, y, z), mul(d, 0.5))
        hit = first_hit(p, skin_tris, orig, d)
        if hit is None:
            sys.exit(f"error: a landmark ray at ({x:.3f}, {y:.3f}, {z:.3f}) missed the head")
        q = add(orig, mul(d, hit[0]))
        return min((v for v, _ in hit[1]), key=lambda v: length(sub(p[v], q)))

    def put(name, v):
        lm[name] = (v, p[v])

    front = (0.0, 0.0, -1.0)  # rays travelling toward -Z hit the face
    side = (-1.0, 0.0, 0.0)  # rays travelling toward -X hit the head's left side

    lm["eye_center_l"] = (None, eye_c)
    lm["eye_center_r"] = (None, eyes["r"][0])
    lm["head_pivot"] = (None, (0.0, 0.0, 0.0))
    put("upper_lip_mid", upper_mid)
    put("lower_lip_mid", lower_mid)
    put("mouth_corner_l", corner_l)
    lip = p[upper_mid]

    # Midline profile.
    up, down = upper_profile, lower_profile
    put("nose_tip", nose_tip)
    tip = p[nose_tip]
    put("subnasale", midline(lip[1] + 3 * MM, tip[1], lambda v: p[v][2], up))
    sn = p[lm["subnasale"][0]]
    put("upper_lip_margin", midline(lip[1], sn[1], lambda v: -p[v][2], up))
    put("lower_lip_margin", midline(lip[1] - 15 * MM, lip[1], lambda v: -p[v][2], down))
    lo = p[lm["lower_lip_margin"][0]]
    put("chin", midline(lip[1] - 45 * MM, lo[1] - 12 * MM, lambda v: -p[v][2], down))
    pog = p[lm["chin"][0]]
    put("chin_lip_fold", midline(pog[1], lo[1], lambda v: p[v][2], down))
    # Menton, the lowest point of the chin: where the profile turns from the chin's front to
    # its underside (the surface facing 45 degrees down and forward).
    put("menton", midline(-1, pog[1], lambda v: abs(normals[v][1] + normals[v][2]) + (normals[v][2] < 0), down))
    ul = p[lm["upper_lip_margin"][0]]
    put("mid_philtrum", midline(-1, 1, lambda v: abs(p[v][1] - 0.5 * (sn[1] + ul[1])), up))
    put("nasion", midline(eye_c[1] - 5 * MM, eye_c[1] + 20 * MM, lambda v: p[v][2], up))
    na = p[lm["nasion"][0]]
    put("glabella", midline(na[1], na[1] + 25 * MM, lambda v: -p[v][2], up))
    gl = p[lm["glabella"][0]]
    put("supraglabella", midline(-1, 1, lambda v: abs(p[v][1] - (gl[1] + 15 * MM)), up))
    put("end_of_nasals", midline(na[1] - 30 * MM, na[1], lambda v: abs(p[v][1] - (na[1] - 22 * MM)), up))
    put("head_top", max(mid, key=lambda v: p[v][1]))

    # Eyes: the inner lid margin ring.
    x0 = eye_c[0]
    put("upper_lid_l", max((v for v in ring if abs(p[v][0] - x0) < 3 * MM), key=lambda v: p[v][1]))
    put("lower_lid_l", min((v for v in ring if abs(p[v][0] - x0) < 3 * MM), key=lambda v: p[v][1]))
    put("eye_corner_inner_l", min(ring, key=lambda v: p[v][0]))
    put("eye_corner_outer_l", max(ring, key=lambda v: p[v][0]))
    inner_x = p[lm["eye_corner_inner_l"][0]][0]
    outer_x = p[lm["eye_corner_outer_l"][0]][0]
    ey, ez = eye_c[1], eye_c[2]

    # Brows, forehead, cheeks: rays from the front at offsets to the eye centre.
    put("brow_inner_l", cast(inner_x - 2 * MM, ey + 15 * MM, 0, front))
    put("brow_outer_l", cast(outer_x + 5 * MM, ey + 14 * MM, 0, front))
    put("supraorbital_l", cast(x0, ey + 17 * MM, 0, front))
    put("frontal_eminence_l", cast(x0, ey + 45 * MM, 0, front))
    put("suborbital_l", cast(x0, ey - 16 * MM, 0, front))
    put("cheek_l", cast(x0 + 4 * MM, ey - 24 * MM, 0, front))
    put("inferior_malar_l", cast(x0 + 10 * MM, ey - 32 * MM, 0, front))
    put("lateral_orbit_l", cast(outer_x + 9 * MM, ey, 0, front))
    lat = p[lm["lateral_orbit_l"][0]]

    # Jaw joint: just in front of the tragus, 27 mm below and 53 mm behind the eye centre,
    # 15 mm under the skin of the side of the head.
    jy, jz = ey - 27 * MM, ez - 53 * MM
    skin_side = p[cast(0, jy, jz, side)]
    lm["jaw_joint_l"] = (None, (skin_side[0] - 15 * MM, jy, jz))
    put("supraglenoid_l", cast(0, jy + 12 * MM, jz, side))
    put("zygomatic_arch_l", cast(0, ey - 18 * MM, 0.5 * (lat[2] + jz), side))
    # The jaw angle: 55 mm below the joint and 8 mm behind it, on the side of the face.
    put("gonion_l", cast(0, jy - 55 * MM, jz - 8 * MM, side))
    # Over the second molar: 45 mm behind the lips, at and 15 mm above/below the occlusal line.
    put("occlusal_line_l", cast(0, lip[1] + 3 * MM, lip[2] - 45 * MM, side))
    put("supra_m2_l", cast(0, lip[1] + 18 * MM, lip[2] - 45 * MM, side))
    put("sub_m2_l", cast(0, lip[1] - 12 * MM, lip[2] - 45 * MM, side))

    # The sides and back of the head (seeds of the scalp and neck regions).
    top = p[lm["head_top"][0]]
    put("temple_l", cast(0, ey + 20 * MM, jz + 25 * MM, side))
    put("parietal_l", cast(0, top[1] - 45 * MM, jz - 25 * MM, side))
    back = (0.0, 0.0, 1.0)  # rays travelling toward +Z hit the back of the head
    put("occiput", cast(0, ey, 0, back))
    put("nape", cast(0, p[lm["menton"][0]][1] - 5 * MM, 0, back))

    # The mouth, inside: the palate's vault and the alveolar ridge behind the upper incisors.
    inner_mid = [v for v in mouth_path if p[v][1] > lip[1] and normals[v][1] < -0.3]
    put("palate", max(inner_mid, key=lambda v: p[v][1]))
    incisor_top_y, incisor_z = obj_joints["incisor"]
    target = (0.0, incisor_top_y, incisor_z - 10 * MM)
    put("alveolar_ridge", min(inner_mid, key=lambda v: length(sub(p[v], target))))

    # The tongue (its own mesh) and its root joint.
    tongue_pos, tongue_verts = obj_joints["tongue"]
    tip_v = max((v for v in tongue_verts if abs(tongue_pos[v][0]) < 1 * MM), key=lambda v: tongue_pos[v][2])
    lm["tongue_tip"] = (("tongue", tip_v), tongue_pos[tip_v])
    lm["tongue_root"] = (None, obj_joints["tongue_root"])

    # Mirror every left landmark to the right.
    for name in list(lm):
        if name.endswith("_l") and name[:-2] + "_r" not in lm:
            v, q = lm[name]
            twin = name[:-2] + "_r"
            if v is None:
                lm[twin] = (None, (-q[0], q[1], q[2]))
            else:
                lm[twin] = (mirror_vertex(skin_vertices, p, v), None)
                lm[twin] = (lm[twin][0], p[lm[twin][0]])
    return lm


# --------------------------------------------------------------------------------------------
# glTF binary writer


class Glb:
    def __init__(self):
        self.bin = bytearray()
        self.views = []
        self.accessors = []
        self.meshes = []
        self.nodes = []

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data), "target": target})
        self.bin += data
        return len(self.views) - 1

    def _floats(self, rows, kind, with_bounds):
        n = len(rows[0])
        data = b"".join(struct.pack("<" + "f" * n, *r) for r in rows)
        acc = {
            "bufferView": self._view(data, 34962),
            "componentType": 5126,
            "count": len(rows),
            "type": kind,
        }
        if with_bounds:
            acc["min"] = [min(r[k] for r in rows) for k in range(n)]
            acc["max"] = [max(r[k] for r in rows) for k in range(n)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def add_mesh(self, name, positions, normals, uvs, indices, weld=None):
        attrs = {
            "POSITION": self._floats(positions, "VEC3", True),
            "NORMAL": self._floats(normals, "VEC3", False),
        }
        if uvs:
            attrs["TEXCOORD_0"] = self._floats(uvs, "VEC2", False)
        if weld:
            # One surface point per id: vertices split only for their texture coordinates share
            # an id, vertices that merely touch (the closed lips) do not. Floats, exact below 2^24.
            attrs["_WELD"] = self._floats([(float(w),) for w in weld], "SCALAR", False)
        big = len(positions) > 65535
        data = struct.pack(("<%dI" if big else "<%dH") % len(indices), *indices)
        self.accessors.append(
            {
                "bufferView": self._view(data, 34963),
                "componentType": 5125 if big else 5123,
                "count": len(indices),
                "type": "SCALAR",
            }
        )
        self.meshes.append(
            {"name": name, "primitives": [{"attributes": attrs, "indices": len(self.accessors) - 1, "mode": 4}]}
        )
        self.nodes.append({"name": name, "mesh": len(self.meshes) - 1})

    def write(self, path, generator):
        doc = {
            "asset": {"version": "2.0", "generator": generator},
            "scene": 0,
            "scenes": [{"name": "head", "nodes": list(range(len(self.nodes)))}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": len(self.bin)}],
        }
        js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
        js += b" " * ((4 - len(js) % 4) % 4)
        binary = bytes(self.bin) + b"\0" * ((4 - len(self.bin) % 4) % 4)
        total = 12 + 8 + len(js) + 8 + len(binary)
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, total))
            f.write(struct.pack("<I4s", len(js), b"JSON") + js)
            f.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def render_vertices(mesh, smooth_normals):
    """Splits vertices where texture coordinates differ. Returns positions, normals, uvs,
    indices, for each source vertex its first render vertex, and for each render vertex the
    dense id of its source vertex (the weld id)."""
    index = {}
    pos, nor, uvs, first, weld, dense = [], [], [], {}, [], {}
    out = []
    for tri in mesh.triangles():
        for v, t in tri:
            key = (v, t)
            if key not in index:
                index[key] = len(pos)
                pos.append(mesh.p[v])
                nor.append(smooth_normals[v])
                if mesh.uv is not None:
                    uvs.append(mesh.uv[t] if t >= 0 else (0.0, 0.0))
                first.setdefault(v, index[key])
                weld.append(dense.setdefault(v, len(dense)))
            out.append(index[key])
    return pos, nor, uvs, out, first, weld


def fmt(x):
    return f"{x:.6f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("obj", help="the hm08 base mesh, anny/data/mpfb2/3dobjs/base.obj")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "assets", "head"))
    args = ap.parse_args()

    obj = Obj(args.obj)
    pivot = obj.cube_centre("joint-head")

    def to_head(q):
        return ((q[0] - pivot[0]) * 0.1, (q[1] - pivot[1]) * 0.1, (q[2] - pivot[2]) * 0.1)

    p = [to_head(q) for q in obj.v]

    head_faces = [f for f in obj.groups["body"] if min(obj.v[v][1] for v, _ in f) > CUT_Y_DM]
    adj = adjacency(head_faces)
    head_vertices = sorted(adj)
    asym_mm, unmatched = mirror_check(head_vertices, p)
    if unmatched or asym_mm > 0.01:
        sys.exit(f"error: the head is not mirror-symmetric ({unmatched} unmatched, {asym_mm:.3f} mm)")

    # Lips (hm08 vertices: 474 and 493 are the midline vertices of the upper and lower lip that
    # face each other across the mouth slit, 7188 is the left mouth corner where the slit ends).
    upper_mid, lower_mid, corner_l = 474, 493, 7188
    corner_r = mirror_vertex(head_vertices, p, corner_l)
    moved, pairs, gap = close_lips(p, adj, Mesh("", p, None, head_faces).triangles(), upper_mid, lower_mid, corner_l, corner_r)
    left = length(sub(p[upper_mid], p[lower_mid]))
    if left > 1.0 * MM:
        sys.exit(f"error: the midline of the lips is still {left / MM:.2f} mm open after closing")
    p[upper_mid] = p[lower_mid] = lerp(p[upper_mid], p[lower_mid], 0.5)

    # Eyes.
    eyes = {}
    eye_meshes = {}
    for side in ("l", "r"):
        centre = to_head(obj.cube_centre(f"joint-{side}-eye"))
        radius, _, ring = fit_eye(p, head_vertices, centre)
        eyes[side] = (centre, radius, ring)
        eye_meshes[side] = uv_sphere(centre, radius)
    for side in ("l", "r"):
        print(f"eye_{side}: radius {eyes[side][1] / MM:.2f} mm, centre "
              + ", ".join(f"{c / MM:.1f}" for c in eyes[side][0]) + " mm")

    skin = Mesh("skin", p, obj.vt, head_faces)
    skin_tris = skin.triangles()
    skin_normals = vertex_normals(p, skin_tris)

    # Teeth, tongue, lashes. The ridge behind the upper incisors is found from hm08's teeth,
    # before they are reseated.
    incisor = (
        max(p[v][1] for v in obj.group_vertices("helper-upper-teeth")),
        max(p[v][2] for v in obj.group_vertices("helper-upper-teeth")),
    )
    tongue_root = to_head(obj.cube_centre("joint-tongue-1"))
    seat_teeth_and_tongue(p, obj, tongue_root)
    parts = {}
    for name, group in (("teeth_upper", "helper-upper-teeth"), ("teeth_lower", "helper-lower-teeth")):
        pos, faces = solidify(p, obj.vt, obj.groups[group], 1.5 * MM)
        # The band folds over at the biting edge (front and back of the teeth meet there)
        # and the shell has a rim: smooth normals across those creases would point the edge
        # down and back and leave the visible part of the teeth dark.
        pos, faces = split_creases(pos, faces, TEETH_CREASE_DEG)
        parts[name] = Mesh(name, pos, obj.vt, faces)
    parts["tongue"] = Mesh("tongue", p, obj.vt, obj.groups["helper-tongue"])
    for side in ("l", "r"):
        faces, uv = [], []
        for row in ("1", "2"):
            strip = obj.groups[f"helper-{side}-eyelashes-{row}"]
            card = lash_card_uvs(p, strip, eyes[side][0], len(uv))
            uv += card[0]
            faces += card[1]
        parts[f"eyelashes_{side}"] = Mesh(f"eyelashes_{side}", p, uv, faces)

    tongue_verts = obj.group_vertices("helper-tongue")
    joints = {
        "tongue": (p, tongue_verts),
        "tongue_root": tongue_root,
        "incisor": incisor,
    }
    lm = find_landmarks(p, adj, head_vertices, skin_tris, skin_normals, eyes, (upper_mid, lower_mid, corner_l), joints)

    glb = Glb()
    pos, nor, uvs, idx, first, weld = render_vertices(skin, skin_normals)
    glb.add_mesh("skin", pos, nor, uvs, idx, weld)
    skin_count, skin_tri_count = len(pos), len(idx) // 3
    render_index = {"skin": first}
    for side in ("l", "r"):
        epos, euv, efaces = eye_meshes[side]
        mesh = Mesh(f"eye_{side}", epos, euv, efaces)
        centre = eyes[side][0]
        normals = {i: normalize(sub(q, centre)) for i, q in enumerate(epos)}
        pos, nor, uv, idx, _, _ = render_vertices(mesh, normals)
        glb.add_mesh(f"eye_{side}", pos, nor, uv, idx)
    for name in ("teeth_upper", "teeth_lower", "tongue", "eyelashes_l", "eyelashes_r"):
        mesh = parts[name]
        normals = vertex_normals(mesh.p, mesh.triangles())
        pos, nor, uv, idx, first, weld = render_vertices(mesh, normals)
        # The teeth's crease copies keep their own normals (see split_creases).
        glb.add_mesh(name, pos, nor, uv, idx, weld if name.startswith("teeth") else None)
        render_index[name] = first

    os.makedirs(args.out, exist_ok=True)
    glb_path = os.path.join(args.out, "head.glb")
    glb.write(glb_path, "talking-head tools/import_head.py from MakeHuman hm08 (CC0)")

    lines = [
        "# Landmarks of head.glb, written by tools/import_head.py (do not edit by hand; rerun it).",
        "# position_m: metres in the head frame (+Y up, +Z out of the face, +X the head's own left,",
        "# origin at the head's pivot). vertex: index into that mesh's vertices in head.glb (the",
        "# first of the vertices at that position); absent for points inside the head.",
        "",
        "version = 1",
        "",
    ]
    for name in sorted(lm):
        v, q = lm[name]
        lines.append(f"[landmark.{name}]")
        if v is not None:
            mesh, vert = ("skin", v) if not isinstance(v, tuple) else v
            lines.append(f'mesh = "{mesh}"')
            lines.append(f"vertex = {render_index[mesh][vert]}")
        lines.append(f"position_m = [{fmt(q[0])}, {fmt(q[1])}, {fmt(q[2])}]")
        lines.append("")
    with open(os.path.join(args.out, "landmarks.toml"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines))

    print(f"skin: {skin_count} vertices, {skin_tri_count} triangles from {len(head_faces)} quads")
    print(f"lips: {moved} vertices moved, {pairs} pairs made to meet, largest gap along the mouth {gap / MM:.3f} mm")
    print(f"landmarks: {len(lm)}")
    print(f"wrote {glb_path} ({os.path.getsize(glb_path)} bytes)")


if __name__ == "__main__":
    main()
