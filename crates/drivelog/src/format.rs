//! Byte layout constants shared by the reader and the writer (see `docs/drivelog.md`).
//!
//! ```text
//! file   := header block* end
//! header := "PRIBDLOG" u16:version u16:flags(0) u32:json_len json u32:crc32(json)
//! block  := "DLBK" u32:frames u32:raw_len u32:zstd_len u32:crc32(zstd) zstd
//! end    := "DLEN" u64:total_frames u32:crc32(total_frames bytes)
//! ```
//! Integers little-endian. `zstd` is one zstd frame whose content is `frames` MessagePack
//! maps (frame records) back to back, `raw_len` bytes in all.

pub const MAGIC: &[u8; 8] = b"PRIBDLOG";
pub const BLOCK_TAG: &[u8; 4] = b"DLBK";
pub const END_TAG: &[u8; 4] = b"DLEN";
/// Bytes after the tag of a block header.
pub const BLOCK_HEAD_LEN: usize = 16;
/// Upper bound on the header JSON, a block's raw and compressed sizes and its frame count:
/// far above any real log, low enough that damaged size fields cannot ask for absurd memory.
pub const MAX_SECTION_BYTES: u64 = 256 << 20;
pub const MAX_BLOCK_FRAMES: u64 = 1 << 20;
/// Frames per block by default: one second at 20 Hz, so damage costs at most a second and
/// the compressor still sees parked actors repeat.
pub const DEFAULT_BLOCK_FRAMES: usize = 20;
/// zstd level: 3 is zstd's default (fast); higher levels gained little on real logs.
pub const DEFAULT_ZSTD_LEVEL: i32 = 3;
