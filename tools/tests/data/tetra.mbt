# The example of docs/model-source.md: a tetrahedron with one AU, a FEP and a feature point.
mbc-model-source 1
name tetra
centre 0 0 0
v 0 1 0
v -1 -1 1
v 1 -1 1
v 0 -1 -1
f 0 1 2
f 0 2 3
f 0 3 1
f 1 3 2
au AU26 0 1 0 100 0
fep joy AU26 30
fp nose_tip 0
