#pragma once
// The dense products of an Mlp layer without Eigen's GEMM. At layer sizes such as 64 x 64 x 100
// Eigen repacks both operands on every call, and this kernel, which packs nothing, is faster
// (see benchmarks/README.md, 'Measured here'). product(): C = L B with C's row count a compile-time
// multiple of the SIMD width, L column-major and read in place (a column of L is a few
// packets), B read by broadcast, so nothing is packed. narrow_product(): outputs of 1-4 rows as
// dot products. The summation order is fixed by the sizes alone, so results repeat run to run.
#include <type_traits>

#include <Eigen/Core>

#include "lirf/core/types.hpp"

// GCC 12 warns falsely inside Eigen's packet intrinsics (an intentionally undefined register)
// where they are inlined here, and on the packet type as a template argument.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes"

namespace lirf::gemm {

namespace ei = Eigen::internal;
using Index = Eigen::Index;
using Packet = ei::packet_traits<Scalar>::type;
inline constexpr int width = ei::packet_traits<Scalar>::size;
#ifdef EIGEN_VECTORIZE
inline constexpr bool enabled = width > 1;
#else
inline constexpr bool enabled = false;
#endif
// Register tile: row_packets x tile_cols accumulators, row_packets operands of L, one broadcast.
// With 16 registers (AVX2, 8 floats; SSE, 4) a 2 x 5 tile keeps 10 FMA chains in flight, what
// two FMA pipes of latency 5 need; 2 x 6 measured the same and 3 x 4 slower (spills). With 32
// (AVX-512, 16 floats) a 4 x 6 tile. See benchmarks/README.md, 'Kernels'.
inline constexpr bool wide_registers = EIGEN_ARCH_DEFAULT_NUMBER_OF_REGISTERS >= 32;
inline constexpr int row_packets = wide_registers ? 4 : 2;
inline constexpr int tile_cols = wide_registers ? 6 : 5;
// A block of L of row_packets packets is copied into contiguous memory (packed) when L spans
// more than an L1 data cache (32 KiB on the x86 cores we know) and the block is narrow: with 16
// registers a block's column is one 64-byte line, and in a 128-row layer those lines lie 512
// bytes apart, where they share 8 of L1's 64 sets and evict each other within one pass over the
// depth. Packed, the block streams from L1 while the tiles sweep across the columns of B; an L
// that fits L1 (the 64-unit layers of a small network) gains nothing and is read in place. The
// copy is a stack buffer of pack_depth columns, so deeper products (batches above 512 in a
// weight gradient) read L in place, as wide registers always do (their 256-byte columns were
// measured fast in place). Packing moves data only: every sum is taken in the same order.
inline constexpr Index pack_above_bytes = 32 * 1024;
inline constexpr int pack_depth = wide_registers ? 0 : 512;

// What a tile does with its sums. Each output starts from init(row) and ends in store().
// C = L B + bias, then ReLU if Relu (a layer's forward).
template <bool Relu> struct BiasOut {
  Scalar* c; Index ldc; const Scalar* bias;
  Packet init(Index row) const { return ei::ploadu<Packet>(bias + row); }
  void store(Packet v, Index row, Index col) const {
    // max(v, 0) that keeps a NaN, as Eigen's cwiseMax does.
    if constexpr (Relu) v = ei::pandnot(v, ei::pcmp_lt(v, ei::pset1<Packet>(Scalar(0))));
    ei::pstoreu(c + col * ldc + row, v);
  }
};
// C = L B, or C += L B if Add (a weight gradient accumulates).
template <bool Add> struct PlainOut {
  Scalar* c; Index ldc;
  Packet init(Index) const { return ei::pset1<Packet>(Scalar(0)); }
  void store(Packet v, Index row, Index col) const {
    Scalar* p = c + col * ldc + row;
    if constexpr (Add) v = ei::padd(ei::ploadu<Packet>(p), v);
    ei::pstoreu(p, v);
  }
};
// C = (L B) where gate > 0, else 0: the ReLU derivative applied to a backpropagated gradient.
struct ReluGateOut {
  Scalar* c; Index ldc; const Scalar* gate;
  Packet init(Index) const { return ei::pset1<Packet>(Scalar(0)); }
  void store(Packet v, Index row, Index col) const {
    const Index off = col * ldc + row;
    const Packet open = ei::pcmp_lt(ei::pset1<Packet>(Scalar(0)), ei::ploadu<Packet>(gate + off));
    ei::pstoreu(c + off, ei::pand(v, open));
  }
};

// B(r, c) = b[c * cs + r * rs]: a column-major matrix (rs = 1) or the transpose of one (cs = 1).
template <int NP, int NB, class Out>
EIGEN_STRONG_INLINE void tile(const Scalar* l, Index ldl, Index depth, const Scalar* b, Index rs,
                              Index cs, Index row, Index col, const Out& out) {
  Packet start[NP], acc[NB][NP];
  for (int p = 0; p < NP; ++p) start[p] = out.init(row + p * width);
  for (int q = 0; q < NB; ++q)
    for (int p = 0; p < NP; ++p) acc[q][p] = start[p];
  for (Index r = 0; r < depth; ++r) {
    Packet lp[NP];
    for (int p = 0; p < NP; ++p) lp[p] = ei::ploadu<Packet>(l + r * ldl + p * width);
    for (int q = 0; q < NB; ++q) {
      const Packet bq = ei::pset1<Packet>(b[q * cs + r * rs]);
      for (int p = 0; p < NP; ++p) acc[q][p] = ei::pmadd(lp[p], bq, acc[q][p]);
    }
  }
  for (int q = 0; q < NB; ++q)
    for (int p = 0; p < NP; ++p) out.store(acc[q][p], row + p * width, col + q);
}

// The last n < tile_cols columns.
template <int NP, int NB, class Out>
EIGEN_STRONG_INLINE void tail(Index n, const Scalar* l, Index ldl, Index depth, const Scalar* b,
                              Index rs, Index cs, Index row, Index col, const Out& out) {
  if constexpr (NB > 0) {
    if (n == NB) tile<NP, NB>(l, ldl, depth, b, rs, cs, row, col, out);
    else tail<NP, NB - 1>(n, l, ldl, depth, b, rs, cs, row, col, out);
  }
}

// The tiles of one block of rows, left to right; lb is the block's first row.
template <int NP, class Out>
EIGEN_STRONG_INLINE void sweep(const Scalar* lb, Index ldl, Index depth, const Scalar* b, Index rs, Index cs,
                               Index cols, Index row, const Out& out) {
  Index c = 0;
  for (; c + tile_cols <= cols; c += tile_cols)
    tile<NP, tile_cols>(lb, ldl, depth, b + c * cs, rs, cs, row, c, out);
  tail<NP, tile_cols - 1>(cols - c, lb, ldl, depth, b + c * cs, rs, cs, row, c, out);
}

// Out of line on purpose: inlined into a large caller (the kernels benchmark's timing loop),
// GCC 12 allocated the 4 x 6 tile's 24 accumulators worse and the ReLU-gated product lost up to a
// fifth of its speed; compiled on its own, every caller gets the same loop. The tiles' FMAs are
// explicit, so inlining cannot change a sum. A call per block of rows (at least a million flops
// at SAC's shapes) costs nothing.
template <int NP, class Out>
EIGEN_DONT_INLINE void row_block(const Scalar* l, Index ldl, Index depth, const Scalar* b, Index rs, Index cs,
               Index cols, Index row, const Out& out) {
  constexpr int block = NP * width;
  const Scalar* lb = l + row;
  if constexpr (pack_depth > 0) {
    alignas(64) Scalar packed[pack_depth * block];
    if (ldl != block && depth <= pack_depth && depth * ldl * Index(sizeof(Scalar)) > pack_above_bytes) {
      for (Index r = 0; r < depth; ++r)
        for (int p = 0; p < NP; ++p) ei::pstore(packed + r * block + p * width, ei::ploadu<Packet>(lb + r * ldl + p * width));
      return sweep<NP>(packed, block, depth, b, rs, cs, cols, row, out);
    }
  }
  sweep<NP>(lb, ldl, depth, b, rs, cs, cols, row, out);
}

// C (Rows x cols) = L (Rows x depth, column stride ldl) * B (depth x cols), through `out`.
template <int Rows, class Out>
void product(const Scalar* l, Index ldl, Index depth, const Scalar* b, Index rs, Index cs,
             Index cols, const Out& out) {
  static_assert(enabled && Rows % width == 0);
  constexpr int packets = Rows / width, full = packets / row_packets, rest = packets % row_packets;
  for (int k = 0; k < full; ++k) row_block<row_packets>(l, ldl, depth, b, rs, cs, cols, Index(k) * row_packets * width, out);
  if constexpr (rest > 0) row_block<rest>(l, ldl, depth, b, rs, cs, cols, Index(full) * row_packets * width, out);
}

// C (Rows x cols, column-major) = Lt^T B for few rows: Lt is depth x Rows column-major (the
// transpose of a layer's weights), B depth x cols column-major, and each output a dot product
// of two contiguous columns. For a layer's narrow output (a critic's Q, an actor's head).
template <int Rows, int Depth>
void narrow_product(const Scalar* lt, const Scalar* b, Index cols, Scalar* c, const Scalar* bias) {
  static_assert(enabled && Depth % width == 0);
  constexpr int packets = Depth / width;
  for (Index j = 0; j < cols; ++j) {
    const Scalar* bj = b + j * Depth;
    for (int i = 0; i < Rows; ++i) {
      const Scalar* li = lt + i * Depth;
      // Two chains halve the dependency on the FMA latency.
      Packet acc0 = ei::pset1<Packet>(Scalar(0)), acc1 = acc0;
      int p = 0;
      for (; p + 1 < packets; p += 2) {
        acc0 = ei::pmadd(ei::ploadu<Packet>(li + p * width), ei::ploadu<Packet>(bj + p * width), acc0);
        acc1 = ei::pmadd(ei::ploadu<Packet>(li + (p + 1) * width), ei::ploadu<Packet>(bj + (p + 1) * width), acc1);
      }
      if (p < packets) acc0 = ei::pmadd(ei::ploadu<Packet>(li + p * width), ei::ploadu<Packet>(bj + p * width), acc0);
      c[j * Rows + i] = ei::predux(ei::padd(acc0, acc1)) + bias[i];
    }
  }
}

// The packet transpose() moves blocks with: at most 8 floats. Eigen's 16 x 16 ptranspose draws
// GCC 12's false -Wuninitialized wherever GCC compiles it out of line, outside this header's
// pragma (seen on an AVX-512 machine in some translation units and not others), so with AVX-512
// the blocks are 8 x 8 of its half packets (AVX's), the same bits.
using TransposePacket = std::conditional_t<(width > 8), typename ei::unpacket_traits<Packet>::half, Packet>;
inline constexpr int transpose_width = ei::unpacket_traits<TransposePacket>::size;

// out (Cols x Rows) = in^T, both column-major.
template <int Rows, int Cols> EIGEN_DONT_INLINE void transpose(const Scalar* in, Scalar* out) {
  constexpr int w = transpose_width;
  if constexpr (enabled && Rows % w == 0 && Cols % w == 0) {
    for (int j = 0; j < Cols; j += w)
      for (int i = 0; i < Rows; i += w) {
        ei::PacketBlock<TransposePacket, w> blk;
        for (int k = 0; k < w; ++k) blk.packet[k] = ei::ploadu<TransposePacket>(in + (j + k) * Rows + i);
        ei::ptranspose(blk);
        for (int k = 0; k < w; ++k) ei::pstoreu(out + (i + k) * Cols + j, blk.packet[k]);
      }
  } else {
    for (int j = 0; j < Cols; ++j)
      for (int i = 0; i < Rows; ++i) out[i * Cols + j] = in[j * Rows + i];
  }
}

}  // namespace lirf::gemm

#pragma GCC diagnostic pop
