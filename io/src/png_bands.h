// A PNG writer for images that do not repeat (stochastic maps, map.h): rows are rendered in
// parallel ranges of a group of rows, and each chunk of the group's lines is Paeth-filtered and
// deflated by the range that stores the last of its rows, while they are in cache; the chunks are
// joined into one zlib stream, a group's while the next one renders. The chunks' bounds depend
// only on the image's size, so the bytes are the same for any thread count. Rules as codec.h;
// thread-safe.
//
// Level 1 codes literals alone (as zlib's Z_HUFFMAN_ONLY; deflate_literals, hinted_deflate.h):
// on Paeth-filtered rows that never repeat, the matches a search finds cost more than they
// save (2048² stochastic maps of 128² tiles: gravel 69.7 % of the filtered bytes against 70.2 %
// with libdeflate's level 1, grass 75.4 % against 75.7 %, Perlin 53.9 % against 56.1 %), and it
// is five times as fast. Levels 2–9 also try libdeflate's level of the same number on each
// chunk and keep the smaller stream (on such rows, mostly the literals). The search is most of a
// level's time, so at levels 2–6 the chunks of a group (2 MiB of rows rendered together) search
// only when the first 8 KiB of filtered lines of the group's middle chunk at libdeflate's level 1,
// a quick greedy probe, come out over 1/128 smaller than in literals alone (probe_pays; libdeflate
// stores noise 0.4 % smaller than a Huffman code of it, which is no reason to search). Not the
// group's first lines: at the image's top the first is filtered with no row above, and a wood
// shade's passed there, so its first group was searched (0.4 % of its 4096² PNG saved for a third
// of its time; 4 % of a 2048 × 600 window at the plane's top). On a 4096² stochastic map
// no group passes (none of its 256 chunks was smaller searched): 231 → 73 ms for the same bytes
// (BM_MapEncodePng/1 run alone). A colour ramp's RGB rows pass, and come out as small as with a
// probe a chunk; wood's rings do not: 2.2 % larger (5.69 against 5.57 MB at 4096²), in a third
// of the time. One probe a group, not one a chunk: those took about a tenth of a stochastic normal
// map's time. Levels 7–9 search every chunk. Out of memory for the coders is kUnavailable, never
// other bytes. libdeflate only makes whole streams, each ending in a final block: a piece small
// enough to be one block (libdeflate 1.14 split none of 10000 bytes or fewer in our tests, a third
// of those near 12000 at levels 2–9) has its final bit cleared and an empty stored block appended,
// which brings the stream to a byte boundary for the next piece. Where that block's header goes
// depends on how many padding bits the piece's last byte has, which libdeflate does not say: a
// decode of the piece with the likelier ending tells, and checks the piece; then the other. A piece
// that passes neither is stored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/status.h"
#include "png_codec.h"

namespace blendtile {

// Fills `rows` with rows [begin, end) of width × channels floats each, one after another; called
// for every row once, in ranges of at most kBandSourceRows rows, in any order and on many threads
// at once. A source whose rows share work (a normal map's neighbour rows) does it once a range.
using ConcurrentBandSource = std::function<void(int begin, int end, float* rows)>;
inline constexpr int kBandSourceRows = 16;

// The same, one row y at a time into `row`.
using ConcurrentRowSource = std::function<void(int y, float* row)>;

// Or rows [begin, end) handed over one at a time, in order: put(y, row) with width × channels
// floats valid until it returns. The writer stores each at once, where a range's floats (768 KiB
// for 16 RGB rows 4096 wide) would have left the cache; and with no floats to hold, its ranges
// are long, as few as give every thread two of a group of rows rendered together (a normal map
// renders two rows more a range): up to kStreamRows rows, no more ranges than an eighth of the
// group's rows, cut evenly.
using RowPut = std::function<void(int y, const float* row)>;
using ConcurrentRowStream = std::function<void(int begin, int end, const RowPut& put)>;
inline constexpr int kStreamRows = 64;

// Or, at 8 bits, rows [begin, end) stored by the source itself, one at a time, in order: row y's
// width × channels bytes (each quantize_u8 of its float, quantize.h) written at at(y). Ranges as
// a row stream's.
using RowBytesAt = std::function<uint8_t*(int y)>;
using ConcurrentByteRowStream = std::function<void(int begin, int end, const RowBytesAt& at)>;

// A PNG of `channels` (1–4) at options.bits 8 or 16, zlib level options.compression 1–9, every
// row Paeth-filtered.
Status png_encode_bands(int width, int height, int channels, const ConcurrentBandSource& bands,
                        const EncodeOptions& options, const ByteSink& sink);
Status png_encode_bands(int width, int height, int channels, const ConcurrentRowSource& rows,
                        const EncodeOptions& options, const ByteSink& sink);
Status png_encode_row_stream(int width, int height, int channels, const ConcurrentRowStream& rows,
                             const EncodeOptions& options, const ByteSink& sink);
// options.bits 8 (else kInvalidArgument naming "bits").
Status png_encode_row_stream(int width, int height, int channels,
                             const ConcurrentByteRowStream& rows, const EncodeOptions& options,
                             const ByteSink& sink);

// An indexed-colour PNG's palette (PLTE), 1–256 RGB colours of 3 bytes, and how a row of a
// source's floats become its indices (called on many threads at once).
struct PngPalette {
  std::span<const uint8_t> rgb;
  std::function<void(const float* values, size_t n, uint8_t* indices)> store;
};

// The same of an indexed-colour PNG (colour type 3, options.bits 8): `values` one float a pixel,
// stored as `palette` says.
Status png_encode_bands(int width, int height, const PngPalette& palette,
                        const ConcurrentBandSource& values, const EncodeOptions& options,
                        const ByteSink& sink);

// How a piece's deflate stream was joined to the next (png_bands.cc): its last byte's padding
// held the stored block's header, or a byte was added for it, or the piece was stored.
enum class PieceEnding { kFinal, kHeaderInPadding, kHeaderByte, kStored };

// Appends `piece` deflated by `compressor` to `out`: a stream that ends with a final block when
// `last`, else with non-final blocks that end on a byte boundary, where the next piece's stream
// may start. Any size works; pieces over kPieceBytes may be stored.
PieceEnding append_deflate_piece(std::span<const uint8_t> piece, int level, bool last,
                                 std::vector<unsigned char>& out);
inline constexpr size_t kPieceBytes = 8192;

// Whether searching for matches pays on rows like `piece`'s (at most kPieceBytes of filtered
// lines): at libdeflate's level 1 (greedy matching, a quick probe) it is smaller than in literals
// alone (deflate_literals) by over 1/128 of the piece. Uses the calling thread's probe compressor,
// which the writer makes on each thread that probes (png_encode_bands answers kUnavailable when
// it cannot); without one, false.
bool probe_pays(std::span<const uint8_t> piece);
// Raw rows rendered, probed and deflated together: a group is this many bytes of rows (at least
// one row).
inline constexpr size_t kGroupBytes = size_t{2} << 20;

// Appends `data` as stored (uncompressed) deflate blocks, the last one final when `last`.
void append_stored_blocks(std::span<const uint8_t> data, bool last,
                          std::vector<unsigned char>& out);

// PNG's Paeth filter (filter type 4) of bytes [begin, end) of a row, `above` the row above (none
// at the image's top); `pixel` bytes per pixel.
void paeth_filter(const uint8_t* row, const uint8_t* above, size_t begin, size_t end, size_t pixel,
                  uint8_t* out);

// Appends `v` in 4 bytes, big-endian (PNG's and zlib's order).
void put_u32(std::vector<unsigned char>& out, uint32_t v);

// One PNG chunk: its length, type, data and CRC.
Status write_png_chunk(const ByteSink& sink, const char* type, std::span<const unsigned char> data);

// A PNG's start: the signature, IHDR (`bits` a sample; grey, grey + alpha, RGB or RGBA by
// `channels` 1–4, or indexed when `palette` is not empty; no interlacing) and PLTE if indexed.
Status write_png_head(const ByteSink& sink, int width, int height, int bits, int channels,
                      std::span<const uint8_t> palette = {});

// Ok, or kInvalidArgument naming "palette" unless `rgb` is 1–256 colours of 3 bytes.
Status validate_palette(std::span<const uint8_t> rgb);

}  // namespace blendtile
