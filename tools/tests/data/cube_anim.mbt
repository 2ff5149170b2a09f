mbc-model-source 1
# Overlay for cube_split.obj naming split copies: after merging, every reference
# must point at the first copy of its corner (see test_validate.py).
name cube
centre 0 0 0
au AU12L 20 18 60 150 100   # (-1,-1,-1) -> 4, (1,1,1) -> 2
au AU26 17 16 0 100 0       # (1,-1,1) -> 3, (-1,-1,1) -> 5
jaw 0 0 -1  2 0 0  20       # the axis is normalised to (1, 0, 0)
jv 16 1                     # the three copies of (-1,-1,1): one entry (5) after merging
jv 5 1
jv 15 1
fep joy AU12L 160           # outside 60..150: clamped to 150 with a warning
fep joy AU26 30
fp corner 23                # (1,-1,-1) -> 0
