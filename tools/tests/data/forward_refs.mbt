mbc-model-source 1
# References before the records they name: resolved after the whole file.
au AU12L 0 3 60 150 100   # vertices 0 and 3 come later
fep joy AU12L 70          # AU12L above; AU26 comes later
fep joy AU26 30
jv 3 0.5                  # before the jaw record
jaw 0 0 -1  1 0 0  20
au AU26 0 3 0 100 0
f 0 1 2
f 0 2 3
f 0 3 1
f 1 3 2
v 0 1 0
v -1 -1 1
v 1 -1 1
v 0 -1 -1
fp chin 3
