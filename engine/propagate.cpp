// Distance propagation inside the outline: Turquin, Cani, Hughes, "Sketching garments for virtual
// characters" (SBIM 2004), section 5. The paper fills the inside of the outline by starting every
// inside pixel at the mean of the contour values and repeatedly replacing it by a weighted mean of
// its 3x3 neighbourhood. That iteration is Jacobi on the 9-point Laplacian; its fixed point is a
// discrete harmonic function. Jacobi's slowest mode decays by about 1 - 0.6 (pi / n)^2 per sweep
// on an n-pixel-wide domain, so it needs O(n^2) sweeps (tens of thousands at 1024^2, and its
// per-sweep change is then far smaller than its remaining error).
//
// propagate() reaches the same fixed point by full multigrid with the same smoother:
// - Levels: cell-centred 2x2 coarsening, coarse pixel (I, J) covering fine (2I..2I+1, 2J..2J+1).
//   A coarse pixel is Fixed when its block holds a Fixed pixel ("fixed dominates": the Dirichlet
//   boundary never disappears, even where the contour is one pixel thin), else Free when it holds
//   a Free pixel, else Outside. Outside pixels are left out of every average on every level.
// - Coarse operator: the same 3x3 averaging, rediscretised on the coarse level. Since
//   (I - average) ~ -c h^2 Laplacian, a fine residual r becomes a coarse right-hand side 4 r.
// - Restriction: mean of the fine residuals over the Free pixels of the block (fused with the
//   residual computation into one pass). Prolongation: bilinear (9:3:3:1) from the four nearest
//   coarse centres, Outside ones left out and the weights renormalised; Fixed coarse pixels carry
//   a zero correction. Constant prolongation with mean restriction would break the order rule
//   (orders must sum to more than 2 for a second-order operator) and converge far slower.
// - Schedule: the problem itself is restricted (fixed values averaged per block), solved on the
//   coarsest level, then each level is started from the bilinear interpolation of the one below
//   and given one V-cycle (full multigrid, "coarse-to-fine initialisation" followed by a cycle);
//   then V-cycles on the finest level until the whole cycle changes no pixel by more than the
//   tolerance. A V-cycle reduces the error by a roughly constant factor, so its change bounds the
//   remaining error, unlike a single sweep's change.
// Every level pads its arrays by one Outside pixel on each side, so the stencil never branches on
// the image border; sweeps ping-pong between two arrays and run rows in parallel.
#include "propagate.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include "avx2_clone.h"
#include "error.h"
#include "parallel.h"
#include "shared/gs_shared.h"
#include "thread_team.h"

namespace gs {
namespace {

constexpr uint8_t kOutside = uint8_t(PixelClass::Outside);
constexpr uint8_t kFixed = uint8_t(PixelClass::Fixed);
constexpr uint8_t kFree = uint8_t(PixelClass::Free);

struct Level {
  int w = 0, h = 0;                 // pixels, without the padding
  int pw = 0;                       // padded row length, w + 2
  double cost = 1.0;                // pixel count relative to the finest level
  float damping = 1.0f;             // of the smoothing sweeps
  std::vector<uint8_t> cls;         // padded, PixelClass
  std::vector<float> inverseWeight; // 1 / (sum of in-domain neighbour weights); 0 if not Free
  std::vector<float> weight;        // that sum (an integer <= 20) where Free, else 1
  std::vector<float> inDomain;      // 1 where not Outside, else 0 (prolongation weights)
  std::vector<float> x, y, f;       // values (ping-pong with y) and right-hand side
  // Per row j: the columns [first[j], last[j]] hold every pixel that is not Outside (first >
  // last for a row with none). Outside pixels hold 0 in x and y and never change, so the sweeps,
  // residuals and prolongation skip the columns outside that span without changing a bit.
  std::vector<int> first, last;

  size_t at(int i, int j) const { return size_t(i + 1) + size_t(pw) * size_t(j + 1); }
  // Sizes the arrays for a width x height level, reusing their storage. cls, inverseWeight,
  // weight and inDomain get only their padding (Outside, 0, 1, 0): their caller writes every
  // pixel inside it (prepare or coarsen writes cls, computeWeights the other three), so clearing
  // those too would be a wasted pass over cold memory. x, y and f are cleared whole.
  void allocate(int width, int height) {
    w = width;
    h = height;
    pw = w + 2;
    size_t n = size_t(pw) * size_t(h + 2);
    cls.resize(n);
    inverseWeight.resize(n);
    weight.resize(n);
    inDomain.resize(n);
    auto pad = [&](size_t begin, size_t end) {
      std::fill(cls.begin() + long(begin), cls.begin() + long(end), kOutside);
      std::fill(inverseWeight.begin() + long(begin), inverseWeight.begin() + long(end), 0.0f);
      std::fill(weight.begin() + long(begin), weight.begin() + long(end), 1.0f);
      std::fill(inDomain.begin() + long(begin), inDomain.begin() + long(end), 0.0f);
    };
    const size_t rowLength = size_t(pw);
    pad(0, rowLength); // the row below the image
    for (size_t row = 1; row <= size_t(h); ++row) {
      pad(row * rowLength, row * rowLength + 1);                   // column -1
      pad(row * rowLength + rowLength - 1, (row + 1) * rowLength); // column w
    }
    pad(n - rowLength, n); // the row above it
    x.assign(n, 0.0f);
    y.assign(n, 0.0f);
    f.assign(n, 0.0f);
    first.assign(size_t(h), 0);
    last.assign(size_t(h), w - 1);
  }
};

// The row kernels below are also compiled for AVX2 (GS_AVX2_CLONE, engine/avx2_clone.h); every
// reduction here is an exact max, so each version gives the same bits.

size_t rowGrain(int w) {
  return std::max<size_t>(1, size_t(32768) / size_t(std::max(w, 1)));
}

// Stencil sums of the edge and corner neighbours of padded index p.
inline void neighbourSums(const float* x, size_t p, size_t pw, float& edges, float& corners) {
  edges = shared::propagateEdgeSum(x[p - 1], x[p + 1], x[p - pw], x[p + pw]);
  corners = shared::propagateCornerSum(x[p - pw - 1], x[p - pw + 1], x[p + pw - 1], x[p + pw + 1]);
}

// The weights of the pixels begin .. end - 1 of one row from the classes `c` (padded, pixel p's
// row neighbours at p -+ 1, column neighbours at p -+ pw): inverseWeight and weight as
// computeWeights states, written without branches so that the loop vectorises (the neighbour
// counts are small integers: every float here is exact). Returns whether a Free pixel had no
// in-domain neighbour (inverse weight 0), which the caller then makes Fixed.
GS_AVX2_CLONE bool weightsRow(const uint8_t* __restrict c, float* __restrict inverseWeight,
                              float* __restrict weight, size_t begin, size_t end, size_t pw) {
  uint32_t isolated = 0;
  for (size_t p = begin; p < end; ++p) {
    const uint32_t edgeCount = uint32_t(c[p - 1] != kOutside) + uint32_t(c[p + 1] != kOutside) +
                               uint32_t(c[p - pw] != kOutside) + uint32_t(c[p + pw] != kOutside);
    const uint32_t cornerCount =
        uint32_t(c[p - pw - 1] != kOutside) + uint32_t(c[p - pw + 1] != kOutside) +
        uint32_t(c[p + pw - 1] != kOutside) + uint32_t(c[p + pw + 1] != kOutside);
    // shared::propagateInverseWeight's operations (weight sum, then its reciprocal where it is
    // positive, else 0), with the branch as bit masks: GCC keeps a float select or a guarded
    // division as control flow (trapping math) and then does not vectorise.
    const float sum = shared::kPropagateEdgeWeight * float(int(edgeCount)) +
                      shared::kPropagateCornerWeight * float(int(cornerCount));
    const uint32_t hasNeighbour = uint32_t(edgeCount + cornerCount != 0); // sum > 0
    const float quotient = 1.0f / (sum + float(int(1 - hasNeighbour)));   // 1 / sum where > 0
    const uint32_t isFree = uint32_t(c[p] == kFree);
    const uint32_t mask = 0u - (isFree & hasNeighbour);
    inverseWeight[p] = std::bit_cast<float>(std::bit_cast<uint32_t>(quotient) & mask);
    weight[p] = std::bit_cast<float>((std::bit_cast<uint32_t>(sum) & mask) |
                                     (std::bit_cast<uint32_t>(1.0f) & ~mask));
    isolated |= isFree & (1u - hasNeighbour);
  }
  return isolated != 0;
}

// Fills inverseWeight (1 / the sum of the in-domain neighbours' weights; 0 where not Free) and
// weight (that sum where Free, else 1) from cls. A Free pixel with no in-domain neighbour cannot
// be averaged; it becomes Fixed at its current value.
void computeWeights(Level& level, ThreadTeam& team) {
  const size_t pw = size_t(level.pw);
  team.forEach(size_t(level.h), rowGrain(level.w), [&](size_t j) {
    const size_t begin = level.at(0, int(j)), end = begin + size_t(level.w);
    if (!weightsRow(level.cls.data(), level.inverseWeight.data(), level.weight.data(), begin, end,
                    pw))
      return;
    // Rare: a Free pixel alone. Becoming Fixed keeps it in the domain, so no neighbour's
    // weights change.
    for (size_t p = begin; p < end; ++p)
      if (level.cls[p] == kFree && level.inverseWeight[p] == 0.0f)
        level.cls[p] = kFixed;
  });
  // After the loop above: it may turn Free pixels Fixed, which are still in the domain. The
  // padding rows and columns are Outside and keep allocate()'s 0.
  team.forEach(size_t(level.h), rowGrain(level.w), [&](size_t j) {
    const size_t row = level.at(0, int(j));
    const uint8_t* c = level.cls.data() + row;
    float* inDomain = level.inDomain.data() + row;
    int first = level.w, last = -1;
    for (int i = 0; i < level.w; ++i) {
      const bool in = c[i] != kOutside;
      inDomain[i] = in ? 1.0f : 0.0f;
      if (in) {
        first = std::min(first, i);
        last = i;
      }
    }
    level.first[j] = first;
    level.last[j] = last;
  });
}

// The largest change over one row, as the bits of a non-negative float (ordered like the floats,
// and an integer max is a reduction the compiler vectorises). Write: y = damped update of x.
// Measure only (y null): the change a plain undamped sweep would make, i.e. the residual.
template <bool kWrite>
inline __attribute__((always_inline)) uint32_t
sweepRow(const float* __restrict x, const float* __restrict f, const float* __restrict inv,
         float damping, float* __restrict y, size_t begin, size_t end, size_t pw) {
  uint32_t largest = 0;
  for (size_t p = begin; p < end; ++p) {
    float edges, corners;
    neighbourSums(x, p, pw, edges, corners);
    float s = inv[p] > 0.0f ? (kWrite ? damping : 1.0f) : 0.0f;
    float value = shared::propagateUpdate(x[p], edges, corners, inv[p], f[p], s);
    largest = std::max(largest, std::bit_cast<uint32_t>(std::abs(value - x[p])));
    if constexpr (kWrite)
      y[p] = value;
  }
  return largest;
}

GS_AVX2_CLONE uint32_t sweepRowWrite(const float* __restrict x, const float* __restrict f,
                                     const float* __restrict inv, float damping,
                                     float* __restrict y, size_t begin, size_t end, size_t pw) {
  return sweepRow<true>(x, f, inv, damping, y, begin, end, pw);
}

GS_AVX2_CLONE uint32_t sweepRowMeasure(const float* __restrict x, const float* __restrict f,
                                       const float* __restrict inv, size_t begin, size_t end,
                                       size_t pw) {
  return sweepRow<false>(x, f, inv, 1.0f, nullptr, begin, end, pw);
}

// One smoothing sweep x -> y, then swap; returns the largest change. With write = false it only
// measures the largest change a plain (undamped) sweep would make: the residual.
float sweep(Level& level, ThreadTeam& team, bool write = true) {
  std::vector<uint32_t> rowMax(size_t(level.h), 0);
  const size_t pw = size_t(level.pw);
  team.forEach(size_t(level.h), rowGrain(level.w), [&](size_t j) {
    const int first = level.first[j], last = level.last[j];
    if (first > last)
      return; // all Outside: x = y = 0 there, no change
    size_t begin = level.at(first, int(j)), end = level.at(last, int(j)) + 1;
    rowMax[j] = write ? sweepRowWrite(level.x.data(), level.f.data(), level.inverseWeight.data(),
                                      level.damping, level.y.data(), begin, end, pw)
                      : sweepRowMeasure(level.x.data(), level.f.data(), level.inverseWeight.data(),
                                        begin, end, pw);
  });
  if (write)
    std::swap(level.x, level.y);
  return rowMax.empty() ? 0.0f
                        : std::bit_cast<float>(*std::max_element(rowMax.begin(), rowMax.end()));
}

// Class of each coarse pixel from its 2x2 block; the coarse problem's values are the block means
// of the fine Fixed values (Fixed) or Free values (Free).
void coarsen(const Level& fine, Level& coarse, double finestCount, ThreadTeam& team) {
  coarse.allocate((fine.w + 1) / 2, (fine.h + 1) / 2);
  coarse.damping = fine.damping;
  coarse.cost = double(coarse.w) * double(coarse.h) / finestCount;
  team.forEach(size_t(coarse.h), rowGrain(coarse.w), [&](size_t row) {
    const int J = int(row);
    for (int I = 0; I < coarse.w; ++I) {
      float fixedSum = 0.0f, freeSum = 0.0f;
      int fixedCount = 0, freeCount = 0;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          int i = 2 * I + di, j = 2 * J + dj;
          if (i >= fine.w || j >= fine.h)
            continue;
          size_t p = fine.at(i, j);
          if (fine.cls[p] == kFixed) {
            fixedSum += fine.x[p];
            ++fixedCount;
          } else if (fine.cls[p] == kFree) {
            freeSum += fine.x[p];
            ++freeCount;
          }
        }
      size_t P = coarse.at(I, J);
      if (fixedCount) {
        coarse.cls[P] = kFixed;
        coarse.x[P] = fixedSum / float(fixedCount);
      } else if (freeCount) {
        coarse.cls[P] = kFree;
        coarse.x[P] = freeSum / float(freeCount);
      } else {
        coarse.cls[P] = kOutside; // allocate() wrote only the padding
      }
    }
  });
}

// The residual (weighted mean + rhs - value) in double with the exact weight sum. In float, a
// residual below the rounding of the values (1e-7 of them) is invisible, and a smooth error mode
// that small in residual is (radius / pixel)^2 times larger in value: at 2048^2 that is 1e-3 of
// the range. Computed exactly, the coarse grids see and remove it; the float smoother only adds
// per-pixel rounding, which it does not amplify. Written for a whole row without branches (the
// weight is 1 off Free pixels, whose residuals are never read), so that it vectorises. Columns
// outside the row's span of in-domain pixels are not written: the caller's buffer must hold
// finite values there (they are multiplied by 0).
GS_AVX2_CLONE void residualRow(const Level& level, int j, double* __restrict out) {
  const size_t pw = size_t(level.pw);
  const size_t row = level.at(0, j);
  const float* __restrict x = level.x.data() + row;
  const float* __restrict f = level.f.data() + row;
  const float* __restrict weight = level.weight.data() + row;
  const long w = long(pw);
  const int last = level.last[size_t(j)];
  for (int i = level.first[size_t(j)]; i <= last; ++i) {
    double edges = (double(x[i - 1]) + double(x[i + 1])) + (double(x[i - w]) + double(x[i + w]));
    double corners = (double(x[i - w - 1]) + double(x[i - w + 1])) +
                     (double(x[i + w - 1]) + double(x[i + w + 1]));
    double sum = double(shared::kPropagateEdgeWeight) * edges +
                 double(shared::kPropagateCornerWeight) * corners;
    out[i] = sum / double(weight[i]) + double(f[i]) - double(x[i]);
  }
}

// restrictResidual's blocks begin .. end - 1 of a coarse row whose two fine rows are both in the
// image and whose blocks are all two pixels wide: the general loop there with its edge tests
// folded away (the same operations in the same order, so the same bits), as a row kernel.
GS_AVX2_CLONE void restrictFullBlocks(const uint8_t* __restrict c0, const uint8_t* __restrict c1,
                                      const double* __restrict r0, const double* __restrict r1,
                                      const uint8_t* __restrict C, float* __restrict X,
                                      float* __restrict F, int begin, int end) {
  // The selects are integer masks and conversions (GCC keeps float selects and a guarded
  // division as control flow, and then does not vectorise); the values are those of the general
  // loop: the 0 / 1 weights and their count are exact, the division by a zero count is replaced
  // by one by 1 whose result is then masked away.
  for (int I = begin; I < end; ++I) {
    const int i0 = 2 * I, i1 = 2 * I + 1;
    const int32_t f00 = c0[i0] == kFree, f10 = c0[i1] == kFree;
    const int32_t f01 = c1[i0] == kFree, f11 = c1[i1] == kFree;
    double sum = 0.0;
    sum += double(f00) * r0[i0];
    sum += double(f10) * r0[i1];
    sum += double(f01) * r1[i0];
    sum += double(f11) * r1[i1];
    const int32_t count = ((f00 + f10) + f01) + f11;
    const float value = float(4.0 * sum / double(count + int32_t(count == 0)));
    const uint32_t keep = 0u - uint32_t((C[I] == kFree) & (count > 0));
    X[I] = 0.0f;
    F[I] = std::bit_cast<float>(std::bit_cast<uint32_t>(value) & keep);
  }
}

// Coarse right-hand side = 4 * mean fine residual over the block's Free pixels; coarse values
// (the correction) start at 0, Fixed ones included.
void restrictResidual(const Level& fine, Level& coarse, ThreadTeam& team) {
  team.forChunks(size_t(coarse.h), rowGrain(coarse.w), [&](size_t J0, size_t J1) {
    std::vector<double> residuals(2 * size_t(fine.w));
    for (size_t J = J0; J < J1; ++J) {
      const int rows = std::min(2, fine.h - 2 * int(J));
      for (int dj = 0; dj < rows; ++dj)
        residualRow(fine, 2 * int(J) + dj, residuals.data() + size_t(dj) * size_t(fine.w));
      // Sums over the block's Free pixels, in the block's order (row by row, left to right); a
      // pixel that is not Free adds an exact 0 (its residual is finite), as skipping it would.
      const uint8_t* c0 = fine.cls.data() + fine.at(0, 2 * int(J));
      const uint8_t* c1 = fine.cls.data() + fine.at(0, 2 * int(J) + 1);
      const double* r0 = residuals.data();
      const double* r1 = residuals.data() + size_t(fine.w);
      const size_t P0 = coarse.at(0, int(J));
      const uint8_t* C = coarse.cls.data() + P0;
      float* X = coarse.x.data() + P0;
      float* F = coarse.f.data() + P0;
      // Columns past the fine image's edge (odd widths) and a missing second row count as not Free.
      const int fullBlocks = fine.w / 2;
      // Only the coarse row's span can hold Free or Fixed pixels; past it X and F keep the 0
      // that allocate() gave them (no pass changes an Outside pixel), so skipping is exact.
      const int first = coarse.first[J], last = coarse.last[J];
      int I = first;
      if (rows == 2) {
        const int end = std::max(I, std::min(last + 1, fullBlocks));
        restrictFullBlocks(c0, c1, r0, r1, C, X, F, I, end);
        I = end;
      }
      for (; I <= last; ++I) {
        const int i0 = 2 * I, i1 = 2 * I + 1;
        const bool hasRight = I < fullBlocks;
        const double m00 = c0[i0] == kFree ? 1.0 : 0.0;
        const double m10 = hasRight && c0[i1] == kFree ? 1.0 : 0.0;
        const double m01 = rows > 1 && c1[i0] == kFree ? 1.0 : 0.0;
        const double m11 = rows > 1 && hasRight && c1[i1] == kFree ? 1.0 : 0.0;
        double sum = 0.0;
        sum += m00 * r0[i0];
        sum += m10 * (hasRight ? r0[i1] : 0.0);
        sum += m01 * (rows > 1 ? r1[i0] : 0.0);
        sum += m11 * (rows > 1 && hasRight ? r1[i1] : 0.0);
        const double count = ((m00 + m10) + m01) + m11;
        X[I] = 0.0f;
        F[I] = C[I] == kFree && count > 0.0 ? float(4.0 * sum / count) : 0.0f;
      }
    }
  });
}

// One fine row of prolong; returns its largest interpolated magnitude. `even` and `odd` are
// scratch of at least coarse.w floats.
GS_AVX2_CLONE float prolongRow(const Level& coarse, Level& fine, bool add, size_t jj,
                               float* __restrict even, float* __restrict odd) {
  int j = int(jj);
  int J = j / 2, J2 = (j & 1) ? J + 1 : J - 1;
  // Coarse rows J (the block's own) and J2 (the nearer neighbour row) at column 0; columns -1
  // and coarse.w are padding.
  const float* __restrict xa = coarse.x.data() + coarse.at(0, J);
  const float* __restrict xb = coarse.x.data() + coarse.at(0, J2);
  const float* __restrict ma = coarse.inDomain.data() + coarse.at(0, J);
  const float* __restrict mb = coarse.inDomain.data() + coarse.at(0, J2);
  const size_t row = fine.at(0, j);
  float* __restrict fx = fine.x.data() + row;
  const uint8_t* __restrict fc = fine.cls.data() + row;
  // Only the row's span of in-domain pixels can hold Free ones (rounded out to whole pairs).
  const int first = fine.first[jj], last = fine.last[jj];
  if (first > last)
    return 0.0f;
  // Fine pixel i = 2I + s takes coarse columns I and I2 = I + (s ? 1 : -1). First, for every
  // coarse column of the span, the interpolated value of both its fine pixels (one loop without
  // branches, which vectorises); the value is only used at Free fine pixels, whose weight is
  // never 0 (the block's own coarse pixel is never Outside when it holds a Free pixel).
  const int I0 = first / 2, I1 = std::min(coarse.w, last / 2 + 1);
  auto interpolate = [&](int I, int I2) {
    float sum = 0.0f;
    sum += (9.0f * ma[I]) * xa[I];
    sum += (3.0f * ma[I2]) * xa[I2];
    sum += (3.0f * mb[I]) * xb[I];
    sum += (1.0f * mb[I2]) * xb[I2];
    float weight = ((9.0f * ma[I] + 3.0f * ma[I2]) + 3.0f * mb[I]) + mb[I2];
    return sum / weight;
  };
  for (int I = I0; I < I1; ++I) {
    even[I] = interpolate(I, I - 1);
    odd[I] = interpolate(I, I + 1);
  }
  // The largest |value| over the Free pixels as the bits of a non-negative float (an integer max
  // vectorises; a float one does not), NaN counted as 0 as std::max(largest, NaN) leaves it.
  // Written once per value of `add` (kAdd), so that each loop is free of branches.
  uint32_t largest = 0;
  auto pass = [&](auto addTag) {
    constexpr bool kAdd = decltype(addTag)::value;
    // Selects as bit masks too: GCC keeps a float select as control flow and does not vectorise.
    auto one = [&](int i, float value) {
      const uint32_t isFree = 0u - uint32_t(fc[i] == kFree);
      const uint32_t bits = std::bit_cast<uint32_t>(std::abs(value));
      largest = std::max(largest, bits & isFree & (0u - uint32_t(bits <= 0x7f800000u)));
      const float updated = kAdd ? fx[i] + value : value;
      fx[i] = selectBits(isFree != 0, updated, fx[i]);
    };
    const int pairs = fine.w / 2;
    for (int I = I0, pairEnd = std::min(pairs, last / 2 + 1); I < pairEnd; ++I) {
      one(2 * I, even[I]);
      one(2 * I + 1, odd[I]);
    }
    if ((fine.w & 1) && last == fine.w - 1)
      one(fine.w - 1, even[pairs]); // the last coarse column, its left neighbour as I2
  };
  if (add)
    pass(std::true_type{});
  else
    pass(std::false_type{});
  return std::bit_cast<float>(largest);
}

// Bilinear interpolation of coarse values at the fine Free pixels, added to (add) or replacing
// the fine values. Returns the largest interpolated magnitude. Outside coarse pixels hold 0 and
// weigh 0 (inDomain), so the sum skips them without a branch, with the same rounding as skipping.
float prolong(const Level& coarse, Level& fine, bool add, ThreadTeam& team) {
  std::vector<float> rowMax(size_t(fine.h), 0.0f);
  team.forChunks(size_t(fine.h), rowGrain(fine.w), [&](size_t begin, size_t end) {
    std::vector<float> even(size_t(coarse.w)), odd(size_t(coarse.w));
    for (size_t jj = begin; jj < end; ++jj)
      rowMax[jj] = prolongRow(coarse, fine, add, jj, even.data(), odd.data());
  });
  return rowMax.empty() ? 0.0f : *std::max_element(rowMax.begin(), rowMax.end());
}

struct Solver {
  explicit Solver(std::vector<Level>& workspaceLevels) : levels(workspaceLevels) {}
  std::vector<Level>& levels; // of the workspace; the first `count` are in use
  int count = 1;
  PropagateStats stats;
  ThreadTeam* team = nullptr;
  int preSmooth = 2, postSmooth = 2;

  void smooth(int l, int sweeps, float& change) {
    for (int s = 0; s < sweeps; ++s) {
      float c = sweep(levels[size_t(l)], *team);
      if (l == 0) {
        change += c;
        ++stats.fineSweeps;
      }
      stats.sweepEquivalents += levels[size_t(l)].cost;
    }
  }

  // The coarsest level is at most 4x4 pixels: sweep it to convergence.
  void solveCoarsest(int l) {
    Level& level = levels[size_t(l)];
    for (int s = 0; s < 400; ++s) {
      stats.sweepEquivalents += level.cost;
      if (sweep(level, *team) == 0.0f) // one chunk: runs inline
        break;
    }
  }

  // One V-cycle on level l; returns an upper bound of the largest change it made on level 0.
  float vCycle(int l) {
    if (l + 1 == count) {
      solveCoarsest(l);
      return 0.0f;
    }
    float change = 0.0f;
    smooth(l, preSmooth, change);
    restrictResidual(levels[size_t(l)], levels[size_t(l) + 1], *team);
    stats.sweepEquivalents += levels[size_t(l)].cost;
    vCycle(l + 1);
    float correction = prolong(levels[size_t(l) + 1], levels[size_t(l)], true, *team);
    stats.sweepEquivalents += levels[size_t(l)].cost;
    if (l == 0)
      change += correction;
    smooth(l, postSmooth, change);
    return change;
  }
};

// A run of Free pixels on one row, for the connectivity labelling.
struct Run {
  int row = 0, begin = 0, end = 0; // pixels begin .. end of row
  uint32_t parent = 0;             // union-find
  bool seeded = false;             // touches a Fixed pixel
};

} // namespace

// The hierarchy's arrays and the labelling's, kept between calls: assign() on a vector that
// already has the capacity writes warm memory instead of faulting in fresh pages (a 600^2 level
// is 10 MB over its arrays).
struct PropagateWorkspace::Impl {
  std::vector<Level> levels = std::vector<Level>(32); // never resized: levels stay in place
  std::vector<Run> runs;                              // the labelling's, row by row
  std::vector<uint32_t> rowStart;                     // first run of each row, and the end
};

PropagateWorkspace::PropagateWorkspace() : impl_(std::make_unique<Impl>()) {}
PropagateWorkspace::~PropagateWorkspace() = default;
PropagateWorkspace::PropagateWorkspace(PropagateWorkspace&&) noexcept = default;
PropagateWorkspace& PropagateWorkspace::operator=(PropagateWorkspace&&) noexcept = default;
PropagateWorkspace::PropagateWorkspace(const PropagateWorkspace&) : PropagateWorkspace() {}
PropagateWorkspace& PropagateWorkspace::operator=(const PropagateWorkspace&) {
  impl_ = std::make_unique<Impl>();
  return *this;
}

namespace {

struct Prepared {
  Level& level;      // the workspace's finest level
  float mean = 0.0f; // of the fixed values, subtracted from every value while solving
};

Prepared prepare(const Image& values, const std::vector<uint8_t>& classes,
                 const PropagateOptions& options, PropagateStats& stats, ThreadTeam& team,
                 PropagateWorkspace::Impl& workspace) {
  const PixelGrid& grid = values.grid;
  if (grid.width < 0 || grid.height < 0)
    throw InputError("propagate: image size " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " is negative");
  if (values.values.size() != grid.pixelCount())
    throw InputError("propagate: image has " + std::to_string(values.values.size()) +
                     " values, but its grid has " + std::to_string(grid.pixelCount()) + " pixels");
  if (classes.size() != grid.pixelCount())
    throw InputError("propagate: " + std::to_string(classes.size()) +
                     " pixel classes, but the grid has " + std::to_string(grid.pixelCount()) +
                     " pixels");
  if (!(options.damping > 0.0f && options.damping <= 1.0f))
    throw InputError("propagate: damping " + std::to_string(options.damping) +
                     " is outside (0, 1]");

  Prepared out{workspace.levels[0]};
  Level& level = out.level;
  size_t freeCount = 0;
  level.allocate(grid.width, grid.height);
  level.damping = options.damping;
  double sum = 0.0;
  size_t fixedCount = 0;
  float lo = INFINITY, hi = -INFINITY;
  // Row by row: the classes checked and copied in passes that vectorise, then the few Fixed
  // pixels' values summed in scan order. A row with a bad class is scanned pixel by pixel, so
  // that the first bad pixel in scan order (bad class or non-finite Fixed value) is the one named.
  auto scanRow = [&](int j) {
    for (int i = 0; i < grid.width; ++i) {
      size_t k = grid.index(i, j);
      uint8_t c = classes[k];
      if (c > kFree)
        throw InputError("propagate: pixel (" + std::to_string(i) + ", " + std::to_string(j) +
                         ") has class " + std::to_string(int(c)) + ", not 0, 1 or 2");
      if (c == kFixed) {
        float v = values.values[k];
        if (!std::isfinite(v))
          throw InputError("propagate: fixed pixel (" + std::to_string(i) + ", " +
                           std::to_string(j) + ") has value " + std::to_string(v));
        sum += v;
        ++fixedCount;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  };
  for (int j = 0; j < grid.height; ++j) {
    const uint8_t* c = classes.data() + grid.index(0, j);
    uint32_t largest = 0, anyFixed = 0, rowFree = 0;
    for (int i = 0; i < grid.width; ++i) {
      largest = std::max(largest, uint32_t(c[i]));
      anyFixed |= uint32_t(c[i] == kFixed);
      rowFree += uint32_t(c[i] == kFree);
    }
    if (largest > kFree || anyFixed)
      scanRow(j);
    std::copy_n(c, grid.width, level.cls.data() + level.at(0, j));
    freeCount += rowFree;
  }
  // Values are solved relative to the contour mean: the float rounding of the fixed point, which
  // the O(n^2) condition number amplifies, then scales with the spread of the values rather than
  // with their magnitude. Free pixels start at 0, i.e. at the mean.
  const float mean = fixedCount ? float(sum / double(fixedCount)) : 0.0f;
  out.mean = mean;
  // The tolerance's spread: the caller's, else max - min of the fixed values (1 when all equal).
  stats.scale = options.scale > 0.0f ? options.scale : (fixedCount && hi > lo ? hi - lo : 1.0f);
  for (int j = 0; j < grid.height; ++j) {
    const uint8_t* c = classes.data() + grid.index(0, j);
    const float* v = values.values.data() + grid.index(0, j);
    float* x = level.x.data() + level.at(0, j);
    for (int i = 0; i < grid.width; ++i)
      x[i] = selectBits(c[i] == kFixed, v[i] - mean, x[i]); // others keep allocate()'s 0
  }
  stats.freePixels = freeCount;

  // Free pixels reachable from a Fixed one through Free pixels (8-neighbours, as the stencil);
  // the others are frozen at the mean by making them Fixed. Labelled by row runs of Free pixels
  // (union-find): two runs on adjacent rows touch when their spans, each grown by one pixel,
  // overlap; a run touches the contour when a Fixed pixel lies in its span grown by one pixel on
  // its own row or on either neighbour row. A few thousand runs instead of a flood fill over
  // every pixel.
  std::vector<Run>& runs = workspace.runs;
  std::vector<uint32_t>& rowStart = workspace.rowStart;
  runs.clear();
  rowStart.assign(size_t(grid.height) + 1, 0);
  for (int j = 0; j < grid.height; ++j) {
    rowStart[size_t(j)] = uint32_t(runs.size());
    const uint8_t* c = level.cls.data() + level.at(0, j);
    for (int i = 0; i < grid.width;) {
      if (c[i] != kFree) {
        ++i;
        continue;
      }
      Run run;
      run.row = j;
      run.begin = i;
      while (i < grid.width && c[i] == kFree)
        ++i;
      run.end = i - 1;
      // The span grown by one, on rows j - 1, j and j + 1 (the padding is Outside).
      for (int dj = -1; dj <= 1 && !run.seeded; ++dj) {
        const uint8_t* r = level.cls.data() + level.at(run.begin - 1, j + dj);
        const size_t n = size_t(run.end - run.begin + 3);
        uint8_t any = 0;
        for (size_t k = 0; k < n; ++k)
          any |= uint8_t(r[k] == kFixed);
        run.seeded = any != 0;
      }
      run.parent = uint32_t(runs.size());
      runs.push_back(run);
    }
  }
  rowStart[size_t(grid.height)] = uint32_t(runs.size());
  auto find = [&](uint32_t r) {
    while (runs[r].parent != r) {
      runs[r].parent = runs[runs[r].parent].parent;
      r = runs[r].parent;
    }
    return r;
  };
  for (int j = 0; j + 1 < grid.height; ++j) {
    uint32_t a = rowStart[size_t(j)], aEnd = rowStart[size_t(j) + 1];
    uint32_t b = aEnd, bEnd = rowStart[size_t(j) + 2];
    while (a < aEnd && b < bEnd) {
      if (runs[a].begin <= runs[b].end + 1 && runs[b].begin <= runs[a].end + 1) {
        uint32_t ra = find(a), rb = find(b);
        if (ra != rb) {
          runs[std::max(ra, rb)].parent = std::min(ra, rb);
          runs[std::min(ra, rb)].seeded |= runs[std::max(ra, rb)].seeded;
        }
      }
      // Advance the run that ends first; the other may still touch the next one.
      if (runs[a].end < runs[b].end)
        ++a;
      else
        ++b;
    }
  }
  for (uint32_t r = 0; r < uint32_t(runs.size()); ++r) {
    if (runs[find(r)].seeded)
      continue;
    const Run& run = runs[r];
    for (int i = run.begin; i <= run.end; ++i)
      level.cls[level.at(i, run.row)] = kFixed;
    stats.unconnectedPixels += size_t(run.end - run.begin + 1);
  }
  stats.sweepEquivalents += 1.0; // the labelling pass
  computeWeights(level, team);
  return out;
}

// The solved values of the caller's Free pixels (unconnected ones included: they hold 0).
void writeBack(const Prepared& prepared, const std::vector<uint8_t>& classes, Image& values) {
  const Level& level = prepared.level;
  const PixelGrid& grid = values.grid;
  for (int j = 0; j < grid.height; ++j) {
    const size_t row = grid.index(0, j);
    const float* x = level.x.data() + level.at(0, j);
    const uint8_t* c = classes.data() + row;
    float* out = values.values.data() + row;
    for (int i = 0; i < grid.width; ++i)
      out[i] = selectBits(c[i] == kFree, x[i] + prepared.mean, out[i]);
  }
}

} // namespace

namespace {

// One plain Jacobi sweep of a row in double: y = x + damping * (mean of x's neighbours - x) at
// Free pixels (inverse > 0), y = x elsewhere. Returns the row's largest |y - x|.
GS_AVX2_CLONE double jacobiRow(const double* __restrict x, const double* __restrict inverse,
                               double damping, double* __restrict y, size_t begin, size_t end,
                               size_t pw) {
  double largest = 0.0;
  for (size_t p = begin; p < end; ++p) {
    double edges = (x[p - 1] + x[p + 1]) + (x[p - pw] + x[p + pw]);
    double corners = (x[p - pw - 1] + x[p - pw + 1]) + (x[p + pw - 1] + x[p + pw + 1]);
    double mean = (double(shared::kPropagateEdgeWeight) * edges +
                   double(shared::kPropagateCornerWeight) * corners) *
                  inverse[p];
    double step = inverse[p] > 0.0 ? damping * (mean - x[p]) : 0.0;
    largest = std::max(largest, std::abs(step));
    y[p] = x[p] + step;
  }
  return largest;
}

// The stopping rule of the plain Jacobi reference. A sweep's change is no measure of the error:
// Jacobi's slowest mode shrinks by rho = 1 - O((pixel / size)^2) per sweep, so the error left is
// about change * rho / (1 - rho), 10^4 to 10^6 times the change at the sizes of the bench (a
// per-sweep change under 1e-7 of the range still left 1.35e-3 of error at 1 mm). Once that mode
// dominates, the largest change decays geometrically at rate rho, which is measured from the
// changes themselves: over the last quarter of the sweeps so far and over the quarter before it.
// The two rates must agree within 5% (early on, faster modes make the change fall much faster
// than rho, which would make the estimate far too small), and then the estimated error must be
// under the threshold.
struct JacobiStop {
  std::vector<double> changes; // of every sweep so far
  double estimate = INFINITY;  // of the remaining error, when the rate is settled

  bool converged(double threshold) {
    const size_t k = changes.size();
    if (changes.back() == 0.0) {
      estimate = 0.0;
      return true; // an exact fixed point
    }
    if (k < 64 || k % 16 != 0)
      return false;
    const size_t q = k / 4;
    const double c0 = changes[k - 2 * q - 1], c1 = changes[k - q - 1], c2 = changes[k - 1];
    if (!(c0 > 0.0 && c1 > 0.0 && c2 < c1 && c1 < c0))
      return false;
    const double logA = std::log(c1 / c0) / double(q), logB = std::log(c2 / c1) / double(q);
    if (std::abs(logA - logB) > 0.05 * std::abs(logB))
      return false;
    const double rho = std::exp(logB);
    estimate = c2 * rho / -std::expm1(logB);
    return estimate < threshold;
  }
};

} // namespace

PropagateStats propagatePlainJacobi(Image& values, const std::vector<uint8_t>& classes,
                                    const PropagateOptions& options) {
  PropagateStats stats;
  ThreadTeam team(options.threads);
  PropagateWorkspace workspace;
  Prepared prepared = prepare(values, classes, options, stats, team, workspace.impl());
  Level& level = prepared.level;
  // The reference iterates in double with exact weights: in float, the rounding of every sweep,
  // amplified by the same (size / pixel)^2, leaves a floor of about 1e-3 of the range at 1 mm
  // pixels on the skirt, and the iteration stalls there.
  const size_t pixelCount = level.x.size(), pw = size_t(level.pw);
  std::vector<double> x(pixelCount), y(pixelCount), inverse(pixelCount, 0.0);
  for (size_t p = 0; p < pixelCount; ++p) {
    x[p] = double(level.x[p]);
    if (level.cls[p] == kFree)
      inverse[p] = 1.0 / double(level.weight[p]);
  }
  y = x;
  const double threshold = double(options.tolerance) * double(stats.scale);
  const double damping = double(options.damping);
  std::vector<double> rowMax(size_t(level.h), 0.0);
  JacobiStop stop;
  if (stats.freePixels > stats.unconnectedPixels) {
    while (stats.fineSweeps < options.maxSweepEquivalents) {
      team.forEach(size_t(level.h), rowGrain(level.w), [&](size_t j) {
        const int first = level.first[j], last = level.last[j];
        const size_t row = level.at(0, int(j));
        rowMax[j] = first > last ? 0.0
                                 : jacobiRow(x.data(), inverse.data(), damping, y.data(),
                                             row + size_t(first), row + size_t(last) + 1, pw);
      });
      std::swap(x, y);
      ++stats.fineSweeps;
      stats.sweepEquivalents += 1.0;
      stop.changes.push_back(*std::max_element(rowMax.begin(), rowMax.end()));
      if (stop.converged(threshold)) {
        stats.converged = true;
        break;
      }
    }
    stats.lastChange = float(stop.changes.empty() ? 0.0 : stop.changes.back());
    stats.errorEstimate = stats.converged ? stop.estimate : INFINITY;
  } else {
    stats.converged = true;
  }
  for (size_t p = 0; p < pixelCount; ++p)
    level.x[p] = float(x[p]);
  stats.residual = sweep(level, team, false);
  stats.sweepEquivalents += 1.0;
  writeBack(prepared, classes, values);
  return stats;
}

PropagateStats propagate(Image& values, const std::vector<uint8_t>& classes,
                         const PropagateOptions& options) {
  PropagateWorkspace workspace;
  return propagate(values, classes, options, workspace);
}

PropagateStats propagate(Image& values, const std::vector<uint8_t>& classes,
                         const PropagateOptions& options, PropagateWorkspace& workspace) {
  Solver solver(workspace.impl().levels);
  ThreadTeam team(options.threads);
  solver.team = &team;
  solver.preSmooth = std::max(0, options.preSmooth);
  solver.postSmooth = std::max(0, options.postSmooth);
  PropagateStats& stats = solver.stats;
  Prepared prepared = prepare(values, classes, options, stats, team, workspace.impl());
  if (stats.freePixels == stats.unconnectedPixels) {
    stats.converged = true;
    writeBack(prepared, classes, values);
    return stats;
  }
  const float threshold = options.tolerance * stats.scale;

  // The hierarchy, down to at most 4x4 pixels or until no Free pixel is left.
  std::vector<Level>& levels = solver.levels;
  const double finestCount = double(levels[0].w) * double(levels[0].h);
  while (std::max(levels[size_t(solver.count) - 1].w, levels[size_t(solver.count) - 1].h) > 4 &&
         size_t(solver.count) < levels.size()) {
    const Level& fine = levels[size_t(solver.count) - 1];
    Level& coarse = levels[size_t(solver.count)];
    coarsen(fine, coarse, finestCount, team);
    stats.sweepEquivalents += fine.cost;
    computeWeights(coarse, team);
    bool anyFree = std::find(coarse.cls.begin(), coarse.cls.end(), kFree) != coarse.cls.end();
    if (!anyFree)
      break;
    ++solver.count;
  }

  // Full multigrid: solve the coarsest problem, then start each finer level from it and cycle.
  const int coarsest = solver.count - 1;
  solver.solveCoarsest(coarsest);
  float change = INFINITY;
  for (int l = coarsest - 1; l >= 0; --l) {
    prolong(levels[size_t(l) + 1], levels[size_t(l)], false, team);
    stats.sweepEquivalents += levels[size_t(l)].cost;
    change = solver.vCycle(l);
  }
  if (coarsest == 0) { // tiny image: the coarsest solve was the whole solve
    change = 0.0f;
  } else {
    ++stats.cycles;
  }
  // A cycle shrinks the change by about 4x until float rounding of the values is reached; a
  // tolerance below that floor would otherwise run to the cap. Four cycles in a row without a
  // 10% gain on the best change so far mean the floor: stop, not converged.
  float best = change;
  int stalled = 0;
  while (!(change < threshold) && stats.sweepEquivalents < options.maxSweepEquivalents &&
         stalled < 4) {
    change = solver.vCycle(0);
    ++stats.cycles;
    if (change < 0.9f * best) {
      best = change;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  stats.lastChange = change;
  stats.converged = change < threshold;
  stats.residual = sweep(levels[0], team, false);
  stats.sweepEquivalents += 1.0;
  writeBack(prepared, classes, values);
  return stats;
}

} // namespace gs
