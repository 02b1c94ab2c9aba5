// The vector FAST-9 kernels, written once over a few byte-vector operations and included by fast9.cc once per
// instruction set: inside namespace sse2 with 16-byte vectors, inside namespaces avx2 and avx512 (under target
// pragmas) with 32- and 64-byte vectors. The including namespace provides V, kLanes, Mask (an unsigned integer of
// at least kLanes bits) and kLaneBits, Load, Store, Set1, Zero, SubSat (unsigned saturating a - b), Min, Max, Sub,
// AndNot (~a & b), EqualMask (0xff where a == b) and MoveMask (lane i's top bit as bit i).

// max over the 16 arcs of 9 contiguous circle positions of min over the arc of d, per lane. The arc starting at k
// is [k, k+8]; the arcs starting at an even k and at k - 1 share [k, k+7], so with m8 = min over [k, k+7] both
// are min(m8, max(d[k-1], d[k+8])): 8 such terms, built from pair, quad and octet minima at even starts.
inline V MaxArcMin(const V d[16]) {
  V pair[8], quad[8];
  for (int j = 0; j < 8; ++j) pair[j] = Min(d[2 * j], d[2 * j + 1]);
  for (int j = 0; j < 8; ++j) quad[j] = Min(pair[j], pair[(j + 1) & 7]);
  V best = Zero();
  for (int j = 0; j < 8; ++j) {
    const V octet = Min(quad[j], quad[(j + 2) & 7]);
    const V ends = Max(d[(2 * j + 15) & 15], d[(2 * j + 8) & 15]);
    best = Max(best, Min(octet, ends));
  }
  return best;
}

// Whether some lane of `s` is > t.
inline bool AnyAbove(V s, V t) { return MoveMask(EqualMask(SubSat(s, t), Zero())) != kLaneBits; }

// The circle's differences v - x (darker) or x - v (brighter), saturated at 0, for the kLanes pixels from x.
inline void CircleDifferences(const uchar* const rows[7], int x, V v, bool darker, V d[16]) {
  for (int k = 0; k < 16; ++k) {
    const V p = Load(rows[3 + kCircle[k][1]] + x + kCircle[k][0]);
    d[k] = darker ? SubSat(v, p) : SubSat(p, v);
  }
}

// The scores (S - 1 for a corner, 0 otherwise) of the kLanes pixels from column x into out + x; rows[3 + dy] is
// the image row dy below the scored one (one base pointer per row, so each circle load is base + x + constant).
// Inlined into ScoreRow's loop, so the row pointers stay in registers across blocks.
__attribute__((always_inline)) inline void ScoreBlock(const uchar* const rows[7], int x, V threshold, uchar* out) {
  const V v = Load(rows[3] + x);
  // Every arc of 9 holds two neighbouring compass points (circle positions 0, 4, 8, 12). Where no lane has such a
  // pair beyond the threshold on one side, no lane has a corner on that side, and its arcs are not computed:
  // they could only raise S in lanes where S stays <= t, which score 0 either way.
  V compass_dark[4], compass_bright[4];
  for (int q = 0; q < 4; ++q) {
    const V p = Load(rows[3 + kCircle[4 * q][1]] + x + kCircle[4 * q][0]);
    compass_dark[q] = SubSat(v, p);
    compass_bright[q] = SubSat(p, v);
  }
  V pairs_dark = Zero(), pairs_bright = Zero();
  for (int q = 0; q < 4; ++q) {
    pairs_dark = Max(pairs_dark, Min(compass_dark[q], compass_dark[(q + 1) & 3]));
    pairs_bright = Max(pairs_bright, Min(compass_bright[q], compass_bright[(q + 1) & 3]));
  }
  const bool dark = AnyAbove(pairs_dark, threshold), bright = AnyAbove(pairs_bright, threshold);
  if (!dark && !bright) {  // most blocks of an image
    Store(out + x, Zero());
    return;
  }
  V s = Zero(), d[16];
  if (dark) {
    CircleDifferences(rows, x, v, true, d);
    s = MaxArcMin(d);
  }
  if (bright) {
    CircleDifferences(rows, x, v, false, d);
    s = Max(s, MaxArcMin(d));
  }
  const V not_corner = EqualMask(SubSat(s, threshold), Zero());  // s <= t
  Store(out + x, AndNot(not_corner, Sub(s, Set1(1))));
}

// Scores of the pixels [x_begin, x_end) of the row rows[3] into out[x_begin, x_end). Needs x_end - x_begin >=
// kLanes: the last block is shifted back to end at x_end, rescoring a few pixels rather than reading past it.
void ScoreRow(const uchar* const rows_in[7], int x_begin, int x_end, int threshold, uchar* out) {
  const V t = Set1(static_cast<uchar>(threshold));
  const uchar* const rows[7] = {rows_in[0], rows_in[1], rows_in[2], rows_in[3], rows_in[4], rows_in[5], rows_in[6]};
  for (int x = x_begin;;) {
    ScoreBlock(rows, x, t, out);
    if (x + kLanes >= x_end) break;
    x = std::min(x + kLanes, x_end - kLanes);
  }
}

// Bit i set where the score at x + i is > all 8 neighbours' (three score rows, each readable one byte before x and
// kLanes after it).
inline Mask LocalMaxima(const uchar* above, const uchar* here, const uchar* below, int x) {
  V m = Max(Load(here + x - 1), Load(here + x + 1));
  m = Max(m, Max(Load(above + x - 1), Load(above + x)));
  m = Max(m, Max(Load(above + x + 1), Load(below + x - 1)));
  m = Max(m, Max(Load(below + x), Load(below + x + 1)));
  const V s = Load(here + x);
  return ~MoveMask(EqualMask(SubSat(s, m), Zero())) & kLaneBits;  // s > m
}

// The x in [x_begin, x_end) of the local maxima of the `here` row, ascending, appended to `xs`.
void MaximaRow(const uchar* above, const uchar* here, const uchar* below, int x_begin, int x_end,
               std::vector<int>* xs) {
  for (int x = x_begin; x < x_end; x += kLanes) {
    if (MoveMask(EqualMask(Load(here + x), Zero())) == kLaneBits) continue;  // no corner in this block
    Mask bits = LocalMaxima(above, here, below, x);
    if (x_end - x < kLanes) bits &= (Mask{1} << (x_end - x)) - 1u;
    while (bits != 0) {
      xs->push_back(x + __builtin_ctzll(bits));
      bits &= bits - 1;
    }
  }
}
