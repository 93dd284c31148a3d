#!/usr/bin/env python3
"""Writes the fuzzers' seed corpora into tests/fuzz/corpus/ (small, valid inputs of every
format, plus the map and mission of a tiny planned room). Usage: make_seeds.py VANTAGE_BINARY"""
import os, struct, subprocess, sys, tempfile, shutil

here = os.path.dirname(os.path.abspath(__file__))
corpus = os.path.join(here, 'corpus')
source = os.path.abspath(os.path.join(here, '..', '..'))

def put(kind, name, data):
    d = os.path.join(corpus, kind)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(data if isinstance(data, bytes) else data.encode())

# A tetrahedron, 1 m across.
V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]

def ply_ascii():
    s = 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n' \
        'property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n'
    s += ''.join('%g %g %g\n' % v for v in V) + ''.join('3 %d %d %d\n' % f for f in F)
    return s

def ply_binary():
    h = ('ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n'
         'property float y\nproperty float z\nelement face 4\n'
         'property list uchar int vertex_indices\nend_header\n').encode()
    b = b''.join(struct.pack('<3f', *v) for v in V)
    b += b''.join(struct.pack('<B3i', 3, *f) for f in F)
    return h + b

def ply_cloud():
    return ('ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n'
            'property float z\nproperty float nx\nproperty float ny\nproperty float nz\n'
            'end_header\n' + ''.join('%g %g %g 0 0 1\n' % v for v in V))

put('ply', 'tetra_ascii.ply', ply_ascii())
put('ply', 'tetra_binary.ply', ply_binary())
put('ply', 'cloud_normals.ply', ply_cloud())

def pcd(data_kind):
    h = ('# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n'
         'TYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n'
         'DATA %s\n' % data_kind).encode()
    if data_kind == 'ascii':
        return h + ''.join('%g %g %g\n' % v for v in V).encode()
    if data_kind == 'binary':
        return h + b''.join(struct.pack('<3f', *v) for v in V)
    # binary_compressed: the fields one after the other (all x, all y, all z), LZF-coded as
    # literal runs only (a control byte c < 32 copies the next c + 1 bytes), which is valid LZF.
    raw = b''.join(struct.pack('<4f', *[v[k] for v in V]) for k in range(3))
    lzf = b''
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        lzf += bytes([len(chunk) - 1]) + chunk
    return h + struct.pack('<II', len(lzf), len(raw)) + lzf

for k in ('ascii', 'binary', 'binary_compressed'):
    put('pcd', 'tetra_%s.pcd' % k, pcd(k))
put('pcd', 'normals.pcd', '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n'
    'SIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\n'
    'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0 0 0 1\n1 0 0 0 0 1\n')

put('obj', 'tetra.obj', ''.join('v %g %g %g\n' % v for v in V) +
    ''.join('f %d %d %d\n' % tuple(i + 1 for i in f) for f in F))
put('off', 'tetra.off', 'OFF\n4 4 0\n' + ''.join('%g %g %g\n' % v for v in V) +
    ''.join('3 %d %d %d\n' % f for f in F))
put('xyz', 'tetra.xyz', '# x y z\n' + ''.join('%g %g %g\n' % v for v in V) + '0,0,1,0,0,1\n')

def stl_ascii():
    s = 'solid tetra\n'
    for f in F:
        s += ' facet normal 0 0 0\n  outer loop\n'
        s += ''.join('   vertex %g %g %g\n' % V[i] for i in f)
        s += '  endloop\n endfacet\n'
    return s + 'endsolid tetra\n'

def stl_binary():
    b = b'tetra'.ljust(80, b' ') + struct.pack('<I', len(F))
    for f in F:
        b += struct.pack('<3f', 0, 0, 0) + b''.join(struct.pack('<3f', *V[i]) for i in f)
        b += struct.pack('<H', 0)
    return b

put('stl', 'tetra_ascii.stl', stl_ascii())
put('stl', 'tetra_binary.stl', stl_binary())

put('tsplib', 'five.tsp', 'NAME : five\nTYPE : TSP\nDIMENSION : 5\nEDGE_WEIGHT_TYPE : EUC_2D\n'
    'NODE_COORD_SECTION\n1 0 0\n2 3 0\n3 3 4\n4 0 4\n5 1 2\nEOF\n')
put('tsplib', 'three.atsp', 'NAME : three\nTYPE : ATSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EXPLICIT\n'
    'EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n9999 1 2\n3 9999 4\n5 6 9999\nEOF\n')
put('tsplib', 'geo.tsp', 'NAME : geo\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : GEO\n'
    'NODE_COORD_SECTION\n1 38.24 20.42\n2 39.57 26.15\n3 40.56 25.32\nEOF\n')

# A tiny room (4 x 3 x 2.5 m, walls only), planned: its mission and reference OctoMap.
tmp = tempfile.mkdtemp()
try:
    # Four 0.1 m walls around a 6 x 4 m room, 2.5 m high, each a closed box.
    room = os.path.join(tmp, 'room.obj')
    boxes = [(0, 0, 0, 6, 0.1, 2.5), (0, 3.9, 0, 6, 4, 2.5), (0, 0, 0, 0.1, 4, 2.5),
             (5.9, 0, 0, 6, 4, 2.5)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    with open(room, 'w') as f:
        for n, b in enumerate(boxes):
            for i in range(8):
                f.write('v %g %g %g\n' % (b[3] if i & 1 else b[0], b[4] if i & 2 else b[1],
                                          b[5] if i & 4 else b[2]))
            for a, c, d, e in quads:
                o = 8 * n + 1
                f.write('f %d %d %d\nf %d %d %d\n' % (a + o, c + o, d + o, a + o, d + o, e + o))
    mission = os.path.join(tmp, 'room.json')
    subprocess.run([sys.argv[1], 'plan', room, '-q', '-o', mission], check=True,
                   stdout=subprocess.DEVNULL)
    put('mission', 'room.json', open(mission, 'rb').read())
    put('bt', 'room.reference.bt', open(os.path.join(tmp, 'room.reference.bt'), 'rb').read())
finally:
    shutil.rmtree(tmp)

put('scenario', 'office_floor_people.json',
    open(os.path.join(source, 'samples/scenarios/office_floor_people.json'), 'rb').read())
put('options', 'office_floor.json',
    open(os.path.join(source, 'samples/configs/office_floor.json'), 'rb').read())
put('options', 'empty.json', '{}')
