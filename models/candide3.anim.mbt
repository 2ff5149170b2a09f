# Animation overlay for CANDIDE-3.1.6 (J. Ahlberg, Linkoping University): gives the 113-vertex
# CANDIDE mask the 27 AUs of spec/au_table.csv, a jaw, the six FEPs of spec/fep_table.csv,
# feature points and a texture centre.
#   mbc-pack candide3.wfm --overlay models/candide3.anim.mbt
# Every index below is a CANDIDE vertex index (as in candide3.wfm, before the packer merges
# duplicates). CANDIDE's axes are ours: +y up, the nose (vertex 5, z 0.21) points to +z, and +x
# is the head's own left: the MPEG-4 "l" units of the file move vertices at +x (FAP19
# close_t_l_eyelid moves vertex 21 at x +0.304, FAP53 stretch_l_cornerlip_o moves vertex 31 at
# x +0.246 outward to +x). So L names use the +x vertex, R its mirror at -x.
# docs/model-import.md explains the choices; the vertex roles come from the units of the file.
mbc-model-source 1
name candide3

# Centre of the spherical texture: on the midline at eye height, at the depth of the mask's rim
# (z -0.33), so the whole mask lies in front of or beside it. The bounding-box centre
# (0, 0.10, -0.08) would sit in front of the cheeks' rim.
centre 0 0.1 -0.3

# ---- Action Units: au NAME attach effect min max stationary -------------------------------
# attach = static end, effect = moved vertex; the rest vector attach->effect is the line the
# effect vertex moves along: an extension below 100 % pulls it toward the attach vertex.
# Amplitudes are exactly those of spec/au_table.csv. Each AU has its own effect vertex so that
# no two AUs set the same vertex.

# Brows. CANDIDE has four vertices per brow: 17 inner, 16 middle-upper, 18 middle-lower,
# 15 outer (FAP31/33/35 raise_l_i/m/o_eyebrow). Raisers pull up toward forehead vertices.
au AU1L  1 17  50 120 100    # inner brow raiser: 1 (forehead, x .17 y .80) right above 17
au AU1R 34 50  50 120 100
au AU2L 13 15  70 110 100    # outer brow raiser: 13 (x .44 y .63) above the outer brow 15
au AU2R 46 48  70 110 100
au AU3L 13 16  80 110 100    # third brow unit (not FACS): the middle of the brow, 16
au AU3R 46 49  80 110 100
au AU4L 19 18  50 110 100    # brow lowerer: 18 pulled down and in toward 19 (eye socket top),
au AU4R 52 51  50 110 100    #   the direction of CANDIDE's AUV3 (-0.087, -0.13)

# Nose and upper lip.
au AU9L  23 111  70 110 100  # nose wrinkler: nostril wing 111 (FAP61) pulled up toward the
au AU9R  56 112  70 110 100  #   inner eye corner 23, like levator labii sup. alaeque nasi
au AU10C  6   7  50 100 100  # upper lip raiser, centre: lip top 7 toward the nose base 6 (AUV0)
au AU10L 26  79  70 100 100  # upper lip raiser: upper lip 79 toward the nose wing 26 (AUV0
au AU10R 59  80  70 100 100  #   moves 79 up 0.05); 0.18 long, so 70 % lifts it 0.05

# Mouth corners and lower lip.
au AU12L 27 31  60 150 100   # lip corner puller: corner 31 toward the cheek 27 (FAP41 lift_l_cheek),
au AU12R 60 64  60 150 100   #   the zygomatic line; joy 70 % lifts the corner up and out
au AU16L 32 85  70 120 100   # lower lip depressor: lower lip 85 toward the chin side 32
au AU16R 65 86  70 120 100
au AU17C 10  9 100 130 100   # chin raiser: only extends (100..130): chin boss 9 pushed up from
                             #   the chin tip 10
au AU18L 81 88  70 150 100   # lip puckerer: inner lip corner 88 toward the upper lip 81 (in and
au AU18R 82 89  70 150 100   #   forward); above 100 % it widens the mouth
au AU20   9  8  50 150 100   # lip stretcher: the table has one centred AU20, and one vector cannot
                             #   pull both corners apart; it presses the lower lip 8 up from the
                             #   chin boss 9 (CANDIDE's AUV2 moves 8 up 0.0325)
au AU25   7 40 100 200 100   # lips part: the lower lip's inner edge 40 pushed down from the lip
                             #   top 7; 40 coincides with the upper lip's 87, which stays
au AU26   7 10   0 100   0   # jaw drop: drives the jaw record below, not applied as a vector
                             #   (docs/model-format.md); the vector is lip top -> chin tip
au AU27L 31 32  90 130 100   # mouth stretch: the chin side 32 pushed down from the mouth corner
au AU27R 64 65  90 130 100
au AU45L 22 21  20 100 100   # blink: upper lid 21 (FAP19) down toward the lower lid 22; 20 %
au AU45R 55 54  20 100 100   #   leaves the lids 0.016 apart (AUV6 eyes closed moves 21 by 0.062)

# ---- Jaw -----------------------------------------------------------------------------------
# The vertices of CANDIDE's AUV11 "jaw drop" (AU26/27). A rotation about +x through
# (0, -0.56, -0.42) by 24.5 degrees is the least-squares fit of AUV11's displacements of the
# chin vertices 9, 10, 32, 65 (sum of squared residuals 0.006); it reproduces the lower lip's
# displacements within 15 %.
# Positive rotation about +x moves the chin down and back.
jaw 0 -0.56 -0.42  1 0 0  24.5
jv 40 1      # lower lip, inner edge (coincides with the upper lip's 87, which is not listed)
jv 83 1      # lower lip inner, left (coincides with the upper lip's 81)
jv 84 1      # lower lip inner, right (coincides with 82)
jv  8 1      # lower lip, outer middle
jv 85 1      # lower lip outer, left
jv 86 1      # lower lip outer, right
jv  9 1      # chin boss
jv 10 1      # chin tip
jv 32 1      # chin, left
jv 65 1      # chin, right
jv 88 0.12   # inner lip corners: AUV11 moves them 0.02 where the rotation moves them 0.17
jv 89 0.12

# ---- Facial expressions (spec/fep_table.csv, verbatim) -------------------------------------
# The four entries outside their AU's range (joy AU3L/AU3R 120, joy AU10C 110, surprise AU1L 40)
# are clamped by the packer with a warning (docs/model-format.md).
fep sadness AU1L 120
fep sadness AU1R 120
fep sadness AU2L 110
fep sadness AU2R 110
fep sadness AU3L 110
fep sadness AU3R 110
fep sadness AU4L 70
fep sadness AU4R 70
fep sadness AU12L 140
fep sadness AU12R 140
fep sadness AU16L 110
fep sadness AU16R 110
fep sadness AU18L 85
fep sadness AU18R 85
fep anger AU1L 120
fep anger AU1R 120
fep anger AU2L 70
fep anger AU2R 70
fep anger AU3L 80
fep anger AU3R 80
fep anger AU4L 70
fep anger AU4R 70
fep anger AU9L 70
fep anger AU9R 70
fep anger AU12L 130
fep anger AU12R 130
fep anger AU16L 110
fep anger AU16R 110
fep anger AU18L 85
fep anger AU18R 85
fep joy AU1L 90
fep joy AU1R 90
fep joy AU2L 90
fep joy AU2R 90
fep joy AU3L 120
fep joy AU3R 120
fep joy AU4L 105
fep joy AU4R 105
fep joy AU10C 110
fep joy AU12L 70
fep joy AU12R 70
fep joy AU18L 110
fep joy AU18R 110
fep joy AU26 30
fep fear AU1L 90
fep fear AU1R 90
fep fear AU2L 110
fep fear AU2R 110
fep fear AU3L 110
fep fear AU3R 110
fep fear AU4L 110
fep fear AU4R 80
fep fear AU9L 80
fep fear AU9R 110
fep fear AU12L 140
fep fear AU12R 140
fep fear AU16L 120
fep fear AU16R 120
fep fear AU18L 80
fep fear AU18R 80
fep fear AU26 50
fep disgust AU1L 110
fep disgust AU1R 110
fep disgust AU9L 80
fep disgust AU10C 90
fep disgust AU10L 80
fep disgust AU18L 80
fep surprise AU1L 40
fep surprise AU1R 60
fep surprise AU2L 90
fep surprise AU2R 90
fep surprise AU3L 105
fep surprise AU3R 105
fep surprise AU18L 150
fep surprise AU18R 150
fep surprise AU26 60

# ---- Feature points (vertex roles from CANDIDE's FAP units and geometry) --------------------
fp head_top        0
fp forehead        2
fp glabella        3
fp temple_L       14
fp temple_R       47
fp brow_inner_L   17
fp brow_inner_R   50
fp brow_mid_L     16
fp brow_mid_R     49
fp brow_outer_L   15
fp brow_outer_R   48
fp eye_outer_L    20
fp eye_outer_R    53
fp eye_inner_L    23
fp eye_inner_R    56
fp lid_upper_L    21
fp lid_upper_R    54
fp lid_lower_L    22
fp lid_lower_R    55
fp face_side_L    29
fp face_side_R    62
fp cheek_L        27
fp cheek_R        60
fp nose_tip        5
fp nose_base       6
fp nostril_L     111
fp nostril_R     112
fp nose_wing_L    26
fp nose_wing_R    59
fp mouth_corner_L 31
fp mouth_corner_R 64
fp lip_upper       7
fp lip_lower       8
fp lip_upper_inner 87
fp lip_lower_inner 40
fp chin_boss       9
fp chin           10
fp jaw_L          30
fp jaw_R          63
