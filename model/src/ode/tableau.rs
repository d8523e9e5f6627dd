//! The Rodas5P tableau (Steinebach 2023) and the step-size controller's constants.

// Rodas5P coefficients (Steinebach 2023, Table 1 and the published tableau), W-transformed:
// (I/(γh) − J) k_i = f(Y_i) + Σ_j C_ij k_j / h, with Y_i = y + Σ_j A_ij k_j for i ≤ 6,
// Y_7 = Y_6 + k_6, Y_8 = Y_7 + k_7, y_new = Y_8 + k_8; the error estimate is k_8.
pub(super) const GAMMA: f64 = 0.211_937_563_194_290_14;
pub(super) const A21: f64 = 3.0;
pub(super) const A31: f64 = 2.849_394_379_747_939;
pub(super) const A32: f64 = 0.458_422_422_044_639_23;
pub(super) const A41: f64 = -6.954_028_509_809_101;
pub(super) const A42: f64 = 2.489_845_061_869_568;
pub(super) const A43: f64 = -10.358_996_098_473_584;
pub(super) const A51: f64 = 2.802_998_627_562_896_4;
pub(super) const A52: f64 = 0.507_246_473_622_820_6;
pub(super) const A53: f64 = -0.398_831_254_177_052_4;
pub(super) const A54: f64 = -0.047_211_872_304_046_41;
pub(super) const A61: f64 = -7.502_846_399_306_121;
pub(super) const A62: f64 = 2.561_846_144_803_919;
pub(super) const A63: f64 = -11.627_539_656_261_098;
pub(super) const A64: f64 = -0.182_687_676_599_422_56;
pub(super) const A65: f64 = 0.030_198_172_008_377_946;
pub(super) const C21: f64 = -14.155_112_264_123_755;
pub(super) const C31: f64 = -17.972_960_358_859_52;
pub(super) const C32: f64 = -2.859_693_295_451_294;
pub(super) const C41: f64 = 147.121_502_757_117_16;
pub(super) const C42: f64 = -1.412_214_027_182_13;
pub(super) const C43: f64 = 71.689_402_513_023_58;
pub(super) const C51: f64 = 165.435_170_248_716_76;
pub(super) const C52: f64 = -0.459_282_345_649_112_6;
pub(super) const C53: f64 = 42.909_383_369_586_03;
pub(super) const C54: f64 = -5.961_986_721_573_306;
pub(super) const C61: f64 = 24.854_864_614_690_072;
pub(super) const C62: f64 = -3.000_922_700_283_218_6;
pub(super) const C63: f64 = 47.493_111_002_076_8;
pub(super) const C64: f64 = 5.581_419_782_155_812_5;
pub(super) const C65: f64 = -0.661_069_182_524_947_1;
pub(super) const C71: f64 = 30.912_732_140_285_99;
pub(super) const C72: f64 = -3.120_824_334_993_797_4;
pub(super) const C73: f64 = 77.799_546_460_708_92;
pub(super) const C74: f64 = 34.286_460_282_947_83;
pub(super) const C75: f64 = -19.097_331_116_725_623;
pub(super) const C76: f64 = -28.087_943_162_872_662;
pub(super) const C81: f64 = 37.802_771_233_905_63;
pub(super) const C82: f64 = -3.257_196_902_907_227_6;
pub(super) const C83: f64 = 112.269_188_494_963_27;
pub(super) const C84: f64 = 66.934_723_124_404_7;
pub(super) const C85: f64 = -40.066_189_370_910_02;
pub(super) const C86: f64 = -54.667_802_628_779_68;
pub(super) const C87: f64 = -9.488_616_523_096_27;
// Dense output (order 4): y(s) = (1−s) y0 + s (y1 + (1−s)(H2·k + s (H3·k + s H4·k))).
pub(super) const H2: [f64; 8] = [
    25.948_786_856_663_858,
    -2.557_972_484_584_623_5,
    10.433_815_404_888_879,
    -2.367_925_102_268_520_4,
    0.524_948_541_321_073,
    1.124_108_831_045_040_4,
    0.427_287_619_443_187_4,
    -0.172_022_210_701_554_93,
];
pub(super) const H3: [f64; 8] = [
    -9.915_688_506_951_71,
    -0.968_994_459_411_515_4,
    3.043_803_724_297_845_3,
    -24.495_224_566_215_796,
    20.176_138_334_709_044,
    15.980_663_614_246_51,
    -6.789_040_303_419_874,
    -6.710_236_069_923_372,
];
pub(super) const H4: [f64; 8] = [
    11.419_903_575_922_262,
    2.887_964_514_613_699_4,
    72.921_379_959_960_29,
    80.125_118_346_226_43,
    -52.072_871_366_152_654,
    -59.789_936_252_667_29,
    -0.155_826_842_827_519_13,
    4.883_087_185_713_722,
];
/// Order of the embedded error estimate plus one (the exponent of the controller).
pub(super) const ERROR_ORDER: f64 = 5.0;

/// Redone steps that refine an event's time beyond the interpolant's root
/// ([`Rodas::step`]'s event location).
pub(super) const EVENT_REFINEMENTS: usize = 3;

// Step size controller (Hairer & Wanner's choices for RODAS, with Gustafsson's predictor).
pub(super) const SAFETY: f64 = 0.9;
pub(super) const MAX_GROWTH: f64 = 6.0;
pub(super) const MAX_SHRINK: f64 = 0.2;
