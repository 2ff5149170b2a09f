# Smallest model that uses every section of the packed format: an octahedron
# (6 vertices, 8 triangles) with two AUs, a jaw, one FEP and feature points.
# The C loader tests flip every byte and truncate at every length of its .mbm.
mbc-model-source 1
name octa
centre 0 0 0
v 0 1 0
v 1 0 0
v 0 0 1
v -1 0 0
v 0 0 -1
v 0 -1 0
f 0 2 1
f 0 3 2
f 0 4 3
f 0 1 4
f 5 1 2
f 5 2 3
f 5 3 4
f 5 4 1
au AU12L 0 1 60 150 100
au AU26 0 5 0 100 0
jaw 0 0 -1 1 0 0 20
jv 5 1.0
jv 2 0.5
fep joy AU12L 70
fep joy AU26 30
fp nose_tip 2
fp chin 5
