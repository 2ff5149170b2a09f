mbc-model-source 1
v 0 1 0
v -1 -1 1
v 1 -1 1
f 0 1
