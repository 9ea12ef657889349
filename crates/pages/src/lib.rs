#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! Large buffers the kernel is asked to back with transparent huge pages, and large files
//! mapped rather than copied.
//!
//! Why: a 1M-triangle render touched about 400 MB of fresh memory (the mesh text, the parse,
//! the build's temporaries, the BVH, the image; about 330 MB since leaves were merged and
//! implicit normal indices are no longer stored), and on this kind of machine (a VM) every
//! 4 KiB page fault costs a few microseconds: about 100,000 faults, 0.2 s of CPU time. With
//! the large dense buffers advised, the process takes 28,000 (the rest are small or sparse
//! allocations, which are left alone).
//!
//! The mesh text is the largest of those buffers, and the first: nothing freed before it
//! could be reused, so reading it meant zeroing 77 MB of fresh pages and copying the file
//! into them. [`MappedFile`] maps the page cache's own pages instead (measured on the 77 MB
//! mesh of the 1M-triangle benchmark, `lumen check`, a process that only loads the scene:
//! 0.31 -> 0.24 s wall and 0.53 -> 0.43 s CPU, medians of 15 interleaved runs).
//!
//! This crate holds the workspace's two `unsafe` calls, each behind a safe function:
//! `madvise(MADV_HUGEPAGE)` over whole 2 MiB pages inside an allocation we own (a hint that
//! changes neither the contents nor the validity of any memory, ignored by a kernel without
//! transparent huge pages), and the read-only map of a file (see [`MappedFile`] for what it
//! assumes). Only buffers of at least [`MIN_BYTES`] are advised, and only those a caller fills
//! densely (a sparse array would be backed by whole 2 MiB pages around every byte it touches).
#![deny(unsafe_code)]
#![warn(missing_docs)]

/// Smallest buffer worth advising: a few huge pages.
pub const MIN_BYTES: usize = 4 << 20;

/// The huge page size the advice is aligned to.
const HUGE: usize = 2 << 20;

/// `Vec::with_capacity(capacity)`, its memory advised to be backed by huge pages when large:
/// fill it (push, extend, resize) after this call, since only pages not yet touched are
/// affected.
pub fn vec_with_capacity<T>(capacity: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(capacity);
    advise(&mut v);
    v
}

/// `vec![value; len]` through [`vec_with_capacity`].
pub fn vec_filled<T: Clone>(len: usize, value: T) -> Vec<T> {
    let mut v = vec_with_capacity(len);
    v.resize(len, value);
    v
}

/// Makes room for `additional` more items in `v` as [`vec_with_capacity`] would: when `v`
/// must grow, into a new advised allocation (its items moved there) at least twice as large,
/// so that many calls cost amortised constant time per item, as `Vec::reserve` does.
pub fn reserve<T>(v: &mut Vec<T>, additional: usize) {
    if v.capacity() - v.len() >= additional {
        return;
    }
    let needed = v.len().saturating_add(additional);
    let mut grown = vec_with_capacity(needed.max(v.capacity().saturating_mul(2)));
    grown.append(v);
    *v = grown;
}

/// Advises the whole allocation of `v`: the pages it has not touched yet (a fresh `vec![0;
/// n]` has touched none) will be backed by huge pages.
pub fn advise<T>(v: &mut Vec<T>) {
    let bytes = v.capacity().saturating_mul(std::mem::size_of::<T>());
    if bytes >= MIN_BYTES {
        advise_range(v.as_mut_ptr() as usize, bytes);
    }
}

/// `madvise(MADV_HUGEPAGE)` over the whole huge pages inside `[start, start + len)`.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn advise_range(start: usize, len: usize) {
    let lo = start.next_multiple_of(HUGE);
    let hi = (start + len) / HUGE * HUGE;
    if hi > lo {
        // SAFETY: [lo, hi) lies inside one live allocation of ours and is page-aligned.
        // MADV_HUGEPAGE only sets how the kernel backs the range; it reads and writes no
        // memory and cannot unmap or change any. A failure (no THP support) leaves things
        // as they were, so the result is ignored.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

/// A regular file's bytes, mapped read-only from the page cache: no fresh memory is zeroed and
/// no copy is made, and the pages are unmapped when this is dropped.
///
/// The one assumption, as for every memory-mapped reader (ripgrep's `--mmap` makes the same
/// one): no other program shrinks or rewrites the file while it is mapped. A file rewritten in
/// place would change the bytes under the parser (which then reads a mix of old and new text),
/// and one truncated would end the process with SIGBUS when a page past its new end is read.
/// Scene and mesh files are inputs that nothing writes while a render reads them.
#[derive(Debug)]
pub struct MappedFile {
    map: memmap2::Mmap,
}

impl MappedFile {
    /// Maps the first `len` bytes of `file` (its length when it was opened), read-only and
    /// private. Fails where the file cannot be mapped (not a regular file, a file system
    /// without mmap); callers then read it instead.
    #[allow(unsafe_code)]
    pub fn new(file: &std::fs::File, len: usize) -> std::io::Result<MappedFile> {
        // SAFETY: the map is read-only and private, and only ever read through the `&[u8]`
        // of `Deref`, bounded by `len`. memmap2 maps exactly `len` bytes and unmaps them on
        // drop. What safe Rust cannot rule out is another process changing the file meanwhile
        // (see the type's doc): that is the documented assumption of this type.
        let map = unsafe {
            memmap2::MmapOptions::new()
                .len(len)
                .map_copy_read_only(file)?
        };
        Ok(MappedFile { map })
    }
}

impl std::ops::Deref for MappedFile {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        &self.map
    }
}

/// No transparent huge pages to ask for.
#[cfg(not(target_os = "linux"))]
fn advise_range(_start: usize, _len: usize) {
    let _ = HUGE;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_behave_as_vecs() {
        for n in [0, 10, MIN_BYTES / 4 + 3] {
            let v: Vec<u32> = vec_with_capacity(n);
            assert!(v.is_empty() && v.capacity() >= n);
            let f = vec_filled(n, 7u32);
            assert_eq!(f, vec![7u32; n]);
        }
        // Growing keeps the items, in order, and makes the room asked for.
        let mut v: Vec<u64> = (0..1000).collect();
        reserve(&mut v, 2 * MIN_BYTES / 8);
        assert_eq!(v, (0..1000).collect::<Vec<u64>>());
        assert!(v.capacity() >= 1000 + 2 * MIN_BYTES / 8);
        // Growing by a little at a time doubles the capacity (no copy per call).
        let mut g: Vec<u32> = Vec::new();
        let mut moves = 0;
        for k in 0..10_000u32 {
            let before = g.as_ptr();
            reserve(&mut g, 1);
            moves += usize::from(before != g.as_ptr());
            g.push(k);
        }
        assert!(moves <= 16, "{moves} moves");
        assert_eq!(g, (0..10_000).collect::<Vec<u32>>());
        // Enough room already: the allocation stays.
        let before = v.as_ptr();
        reserve(&mut v, 10);
        assert_eq!(v.as_ptr(), before);
        // Advising a filled or a small buffer changes nothing in it.
        let mut w = vec![3u8; 5 * MIN_BYTES];
        advise(&mut w);
        assert!(w.iter().all(|&b| b == 3));
        let mut tiny = vec![1u8; 10];
        advise(&mut tiny);
        assert_eq!(tiny, [1; 10]);
    }

    /// Where the kernel offers transparent huge pages on request, an advised buffer filled
    /// after the advice is backed by them (read back from /proc/self/smaps).
    #[cfg(target_os = "linux")]
    #[test]
    fn advised_buffers_get_huge_pages_where_the_kernel_offers_them() {
        let mode = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled");
        let offered = mode.is_ok_and(|m| m.contains("[always]") || m.contains("[madvise]"));
        let defrag = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/defrag");
        let at_fault = defrag.is_ok_and(|d| !d.contains("[never]"));
        if !(offered && at_fault) {
            return;
        }
        let len = 16 * HUGE;
        let v = vec_filled(len, 1u8);
        let start = v.as_ptr() as usize;
        let smaps = std::fs::read_to_string("/proc/self/smaps").expect("smaps");
        // The mappings overlapping the buffer, and their AnonHugePages.
        let mut huge_kb = 0;
        let mut inside = false;
        for line in smaps.lines() {
            let first = line.split_whitespace().next().unwrap_or("");
            if let Some((lo, hi)) = first.split_once('-') {
                if let (Ok(lo), Ok(hi)) =
                    (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16))
                {
                    inside = lo < start + len && start < hi;
                    continue;
                }
            }
            if inside {
                if let Some(kb) = line.strip_prefix("AnonHugePages:") {
                    huge_kb += kb
                        .trim()
                        .trim_end_matches("kB")
                        .trim()
                        .parse::<usize>()
                        .unwrap_or(0);
                }
            }
        }
        assert!(v.iter().all(|&b| b == 1));
        // At least half of it: the kernel may fall back to small pages when its memory is
        // fragmented (on an idle machine, all but the partial huge pages at the ends).
        assert!(huge_kb * 1024 >= len / 2, "{huge_kb} kB in huge pages");
    }
}
