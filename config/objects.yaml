# The objects the experiment grasps, by split: the ids its placement step asks for (on a real robot, a person
# or a bin routine is asked for the object by this id: list your own objects here). These are the simulator's catalog
# (cassl_sim.objects: pybullet's random_urdfs meshes rand_NNN, and primitives); tests/sim/test_core.py
# checks that they are. `train` is what learning draws from; set_a (10 of the training objects, seen),
# set_b (10 novel) and set_c (20 novel) are the paper's test sets A, B and C, the profiles' A, B, C.

train: [
  rand_002, rand_003, rand_004, rand_007, rand_008, rand_009, rand_010, rand_012, rand_013, rand_014, rand_016,
  rand_017, rand_018, rand_019, rand_020, rand_021, rand_022, rand_023, rand_026, rand_027, rand_028, rand_029,
  rand_030, rand_031, rand_032, rand_033, rand_035, rand_036, rand_037, rand_039, rand_040, rand_041, rand_042,
  rand_043, rand_044, rand_046, rand_049, rand_050, rand_053, rand_055, rand_056, rand_058, rand_061, rand_062,
  rand_063, rand_064, rand_065, rand_066, rand_067, rand_068, rand_071, rand_072, rand_073, rand_074, rand_077,
  rand_078, rand_079, rand_080, rand_081, rand_082, rand_083, rand_084, rand_086, rand_087, rand_090, rand_092,
  rand_093, rand_094, rand_095, rand_097, rand_100, rand_102, rand_103, rand_105, rand_107, rand_108, rand_109,
  rand_111, rand_113, rand_114, rand_115, rand_116, rand_119, rand_120, rand_121, rand_122, rand_123, rand_125,
  rand_127, rand_128, rand_129, rand_134, rand_135, rand_136, rand_139, rand_141, rand_142, rand_144, rand_146,
  rand_148, rand_149, rand_150, rand_151, rand_152, rand_154, rand_155, rand_156, rand_158, rand_160, rand_162,
  rand_163, rand_164, rand_169, rand_172, rand_173, rand_174, rand_175, rand_176, rand_179, rand_180, rand_181,
  rand_182, rand_183, rand_184, rand_185, rand_186, rand_188, rand_189, rand_192, rand_193, rand_195, rand_197,
  rand_198, rand_201, rand_202, rand_203, rand_205, rand_207, rand_208, rand_210, rand_213, rand_214, rand_216,
  rand_217, rand_218, rand_219, rand_220, rand_221, rand_224, rand_225, rand_230, rand_231, rand_233, rand_236,
  rand_239, rand_240, rand_241, rand_243, rand_245, rand_246, rand_247, rand_248, rand_250, rand_252, rand_254,
  rand_255, rand_256, rand_257, rand_259, rand_260, rand_262, rand_263, rand_264, rand_265, rand_266, rand_267,
  rand_268, rand_269, rand_270, rand_271, rand_272, rand_273, rand_274, rand_279, rand_280, rand_281, rand_282,
  rand_283, rand_284, rand_285, rand_287, rand_288, rand_289, rand_290, rand_291, rand_293, rand_294, rand_299,
  rand_300, rand_302, rand_303, rand_304, rand_305, rand_306, rand_307, rand_308, rand_309, rand_310, rand_312,
  rand_314, rand_316, rand_317, rand_319, rand_321, rand_322, rand_323, rand_324, rand_327, rand_328, rand_329,
  rand_330, rand_331, rand_332, rand_334, rand_336, rand_338, rand_340, rand_341, rand_343, rand_345, rand_346,
  rand_347, rand_348, rand_353, rand_354, rand_355, rand_356, rand_358, rand_359, rand_360, rand_361, rand_362,
  rand_363, rand_365, rand_366, rand_367, rand_369, rand_371, rand_372, rand_375, rand_376, rand_378, rand_379,
  rand_380, rand_381, rand_382, rand_383, rand_384, rand_386, rand_387, rand_388, rand_389, rand_391, rand_392,
  rand_393, rand_394, rand_395, rand_396, rand_398, rand_399, rand_400, rand_401, rand_402, rand_403, rand_404,
  rand_405, rand_406, rand_407, rand_408, rand_409, rand_412, rand_413, rand_414, rand_415, rand_416, rand_417,
  rand_418, rand_420, rand_421, rand_422, rand_423, rand_424, rand_425, rand_426, rand_427, rand_428, rand_429,
  rand_430, rand_431, rand_432, rand_435, rand_436, rand_438, rand_439, rand_440, rand_441, rand_442, rand_443,
  rand_444, rand_445, rand_447, rand_448, rand_449, rand_450, rand_452, rand_453, rand_454, rand_455, rand_456,
  rand_457, rand_458, rand_459, rand_462, rand_463, rand_465, rand_466, rand_469, rand_471, rand_472, rand_474,
  rand_475, rand_478, rand_482, rand_483, rand_484, rand_485, rand_486, rand_487, rand_488, rand_489, rand_490,
  rand_491, rand_492, rand_495, rand_498, rand_500, rand_501, rand_502, rand_503, rand_508, rand_509, rand_516,
  rand_518, rand_519, rand_520, rand_521, rand_523, rand_526, rand_527, rand_528, rand_529, rand_530, rand_533,
  rand_534, rand_535, rand_537, rand_540, rand_541, rand_542, rand_543, rand_544, rand_545, rand_547, rand_548,
  rand_549, rand_550, rand_551, rand_552, rand_553, rand_555, rand_556, rand_558, rand_559, rand_560, rand_561,
  rand_566, rand_570, rand_572, rand_573, rand_577, rand_579, rand_581, rand_582, rand_583, rand_585, rand_586,
  rand_587, rand_588, rand_589, rand_590, rand_591, rand_592, rand_593, rand_594, rand_595, rand_596, rand_597,
  rand_598, rand_600, rand_601, rand_603, rand_605, rand_607, rand_608, rand_610, rand_611, rand_614, rand_619,
  rand_620, rand_621, rand_622, rand_623, rand_624, rand_626, rand_627, rand_628, rand_629, rand_630, rand_631,
  rand_632, rand_633, rand_634, rand_635, rand_636, rand_638, rand_639, rand_640, rand_642, rand_643, rand_644,
  rand_645, rand_646, rand_649, rand_650, rand_651, rand_652, rand_655, rand_656, rand_658, rand_659, rand_660,
  rand_661, rand_662, rand_663, rand_665, rand_666, rand_668, rand_669, rand_670, rand_672, rand_673, rand_674,
  rand_675, rand_677, rand_679, rand_680, rand_681, rand_682, rand_683, rand_684, rand_685, rand_688, rand_689,
  rand_690, rand_691, rand_692, rand_696, rand_697, rand_698, rand_699, rand_700, rand_703, rand_704, rand_706,
  rand_708, rand_709, rand_711, rand_713, rand_714, rand_715, rand_716, rand_717, rand_721, rand_722, rand_724,
  rand_725, rand_726, rand_727, rand_728, rand_729, rand_732, rand_734, rand_735, rand_736, rand_737, rand_738,
  rand_739, rand_740, rand_741, rand_743, rand_744, rand_745, rand_746, rand_747, rand_748, rand_750, rand_751,
  rand_754, rand_756, rand_758, rand_759, rand_760, rand_761, rand_764, rand_765, rand_767, rand_768, rand_769,
  rand_770, rand_773, rand_774, rand_775, rand_776, rand_777, rand_778, rand_779, rand_780, rand_781, rand_784,
  rand_785, rand_786, rand_787, rand_789, rand_791, rand_792, rand_793, rand_795, rand_797, rand_798, rand_799,
  rand_800, rand_801, rand_803, rand_804, rand_806, rand_808, rand_809, rand_810, rand_811, rand_812, rand_814,
  rand_815, rand_816, rand_817, rand_818, rand_819, rand_820, rand_821, rand_822, rand_823, rand_825, rand_826,
  rand_827, rand_829, rand_833, rand_836, rand_837, rand_838, rand_839, rand_841, rand_843, rand_844, rand_845,
  rand_846, rand_847, rand_849, rand_850, rand_851, rand_852, rand_854, rand_855, rand_856, rand_857, rand_858,
  rand_859, rand_860, rand_861, rand_862, rand_863, rand_864, rand_865, rand_866, rand_868, rand_869, rand_871,
  rand_872, rand_875, rand_876, rand_877, rand_878, rand_880, rand_882, rand_885, rand_886, rand_889, rand_890,
  rand_891, rand_892, rand_893, rand_894, rand_895, rand_897, box_06x04x08, box_10x05x05, box_05x05x05,
  box_12x03x03, cyl_06x10, cyl_04x08, cyl_08x05
]
set_a: [
  rand_010, rand_020, rand_030, rand_040, rand_050, rand_080, rand_090, rand_100, rand_120, rand_150
]
set_b: [
  rand_900, rand_901, rand_903, rand_904, rand_905, rand_906, rand_907, rand_908, rand_909, rand_911
]
set_c: [
  rand_951, rand_952, rand_953, rand_955, rand_956, rand_957, rand_958, rand_959, rand_960, rand_963, rand_964,
  rand_967, rand_968, rand_969, rand_972, rand_974, rand_975, rand_976, rand_977, rand_978
]
