mbc-model-source 1
v 0 1 0
v -1 -1 1
v 1 -1 1
v 0 -1 -1
f 0 1 2
f 0 2 3
f 0 3 1
f 1 3 2
au AU12L 0 9999 60 150 100
fp chin 77
