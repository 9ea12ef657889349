//! The chunked parse against the line-by-line one, and the fast paths against the full
//! rules.

/// Calls `f` with every word of 1 to `max_len` bytes over `alphabet`.
fn every_word(alphabet: &[u8], max_len: u32, mut f: impl FnMut(&[u8])) {
    let mut word = Vec::new();
    for len in 1..=max_len {
        for mut code in 0..alphabet.len().pow(len) {
            word.clear();
            for _ in 0..len {
                word.push(alphabet[code % alphabet.len()]);
                code /= alphabet.len();
            }
            f(&word);
        }
    }
}

/// The tests' generator as a closure: reproducible words and lines.
fn random_words(seed: u64) -> impl FnMut() -> u64 {
    let mut rng = lumen_testkit_base::SplitMix(seed);
    move || rng.next_u64()
}

/// What a parse has made so far.
fn made(p: &Parser) -> impl PartialEq + std::fmt::Debug {
    (
        (p.positions.clone(), p.normals.clone(), p.texcoords),
        (p.triangles.clone(), p.triangle_normals.clone()),
        (p.all_normals, p.same_indices),
    )
}

#[test]
fn plain_lines_match_the_full_rules() {
    // Random lines over a mesh alphabet (with separators the fast path does not take, and
    // broken words), each read by a parse with some vertices, normals and texture
    // coordinates defined, by `line` and by `any_line` alone: the same result and the same
    // parse after it. Limits are tested with a parse at its triangle limit.
    let pieces: [&[u8]; 22] = [
        b"v", b"vn", b"f", b"vt", b"l", b" ", b" ", b"  ", b"\t", b"\r", b"\x0c", b"\x0b", b"1",
        b"2", b"12", b"0.5", b"-1.25", b"+3", b"1e3", b"/", b"//", b"x",
    ];
    let mut next = random_words(0x9e37_79b9_7f4a_7c15);
    let before = Counts {
        positions: 5,
        normals: 2,
        texcoords: 1,
        triangles: 0,
    };
    let mut start = Parser::new(1_000, before);
    start.positions = vec![Vec3::ONE; 9];
    start.normals = vec![Vec3::X; 12];
    start.texcoords = 2;
    let mut full = Parser::new(3, before);
    full.positions = vec![Vec3::ONE; 9];
    full.triangles = vec![[0, 1, 2]; 3];
    let (mut fast, mut answered) = (0, 0);
    let mut line = Vec::new();
    let numbers: [&[u8]; 8] = [
        b"0",
        b"1.5",
        b"-0.25",
        b"+2",
        b"1234567",
        b"12345678",
        b"1.",
        b".5",
    ];
    let corners: [&[u8]; 10] = [
        b"1", b"9", b"14", b"15", b"2/1", b"3/3", b"4//1", b"5/2/12", b"6//13", b"7/1/",
    ];
    let seps: [&[u8]; 4] = [b" ", b"  ", b"\t", b" \r"];
    let mut pick = |list: &[&'static [u8]]| list[(next() % list.len() as u64) as usize];
    for _ in 0..100_000 {
        line.clear();
        match pick(&[b"junk", b"vector", b"face"]) {
            b"vector" => {
                line.extend_from_slice(pick(&[b"v", b"vn"]));
                for _ in 0..3 + (pick(&[b"", b"", b"", b"x"]).len()) {
                    line.extend_from_slice(pick(&seps));
                    line.extend_from_slice(pick(&numbers));
                }
            }
            b"face" => {
                line.push(b'f');
                for _ in 0..pick(&[b"", b"x", b"xx", b"xxx", b"xxxx", b"xxxxx"]).len() {
                    line.extend_from_slice(pick(&seps));
                    line.extend_from_slice(pick(&corners));
                }
            }
            _ => {
                // Mostly well-formed starts, so that the fast path is tried.
                line.extend_from_slice(pick(&[b"v ", b"vn ", b"f ", b""]));
                for _ in 0..pick(&[b"", b"x", b"xx", b"xxx", b"xxxx", b"xxxxxxxx"]).len() {
                    line.extend_from_slice(pick(&pieces));
                    line.extend_from_slice(pick(&[b" ", b""]));
                }
            }
        }
        if pick(&[b"", b"", b"", b"\r"]) == b"\r" {
            line.push(b'\r');
        }
        for base in [&start, &full] {
            let (mut a, mut b) = (base.clone(), base.clone());
            let took = a.clone().plain_line(&line);
            let (ra, rb) = (a.line(&line), b.any_line(&line));
            let shown = String::from_utf8_lossy(&line);
            assert_eq!(ra, rb, "{shown:?}");
            assert_eq!(made(&a), made(&b), "{shown:?}");
            fast += took as u32;
            answered += ra.is_ok() as u32;
        }
    }
    // Both paths are exercised, and the fast one on a good part of the lines.
    assert!(
        fast > 30_000 && answered > fast + 10_000,
        "{fast} {answered}"
    );
    // And the lines of a mesh file are taken.
    let mut p = start.clone();
    for l in [
        &b"v 1 2 3"[..],
        b"vn -0.5 0 1\r",
        b"f 1 2 3",
        b"f 1//1 2//2 3//3 4//4",
        b"f 1/1/1\t 2/2/2 3/1/3 ",
    ] {
        assert!(p.plain_line(l), "{}", String::from_utf8_lossy(l));
    }
    assert_eq!(p.triangles.len(), 4);
}

#[test]
fn scan_corner_matches_the_full_rules() {
    // Every word of up to 6 characters over a small alphabet, against a parse that defined
    // 12 positions, 3 texture coordinates and no normals or 5 (in this part and before
    // it): wherever the fast path answers, the full rules give the same corner.
    let alphabet = b"0129/-+ x";
    for (normals_before, normals_here) in [(0, 0), (3, 2)] {
        let before = Counts {
            positions: 10,
            normals: normals_before,
            texcoords: 1,
            triangles: 0,
        };
        let mut p = Parser::new(100, before);
        p.positions = vec![Vec3::ZERO; 2];
        p.normals = vec![Vec3::ZERO; normals_here];
        p.texcoords = 2;
        let plain = |w: &[u8]| {
            p.scan_corner(w, 0)
                .and_then(|(c, end)| (end == w.len()).then_some(c))
        };
        let mut answered = 0;
        every_word(alphabet, 6, |word| {
            if let Some(corner) = plain(word) {
                let full = p.any_corner(word);
                assert_eq!(Ok(corner), full, "{:?}", String::from_utf8_lossy(word));
                answered += 1;
            }
        });
        assert!(answered > 100, "{answered}");
        // The usual forms are answered (0-based indices out); a normal index with no
        // normals defined is left to the full rules, which report it.
        let vn = |n: u32| if normals_here > 0 { Some(n) } else { None };
        let usual = [
            ("12", Some((11, NONE))),
            ("2/3", Some((1, NONE))),
            ("9//5", vn(4).map(|n| (8, n))),
            ("10/1/5", vn(4).map(|n| (9, n))),
        ];
        for (w, expected) in usual {
            assert_eq!(plain(w.as_bytes()), expected, "{w}");
        }
        // Beyond 9 digits the full rules decide (and nothing overflows).
        for w in [
            "1234567890",
            "00000000001",
            "99999999999999999999999",
            "1/1/12345678901",
        ] {
            assert_eq!(plain(w.as_bytes()), None, "{w}");
        }
    }
}

/// The fast path gives the standard parser's bits wherever it answers, and answers for
/// the plain decimals meshes are written with: every word of up to 4 characters over
/// `0-9 . - +`, and 200,000 seeded random decimals of up to 9 digits.
#[test]
fn short_decimal_matches_std_parse() {
    let check = |w: &[u8]| {
        let std = std::str::from_utf8(w)
            .ok()
            .and_then(|s| s.parse::<f32>().ok());
        match super::short_decimal(w) {
            Some(x) => {
                let std = std.unwrap_or_else(|| panic!("std rejects {w:?}"));
                assert_eq!(
                    x.to_bits(),
                    std.to_bits(),
                    "{:?}",
                    String::from_utf8_lossy(w)
                );
                true
            }
            None => false,
        }
    };
    let alphabet = b"0123456789.-+";
    let mut answered = 0;
    every_word(alphabet, 4, |word| answered += check(word) as u32);
    let mut word = Vec::new();
    assert!(answered > 10_000, "{answered}");
    let mut next = random_words(0x2545_f491_4f6c_dd1d);
    let mut fast = 0;
    for _ in 0..200_000 {
        let r = next();
        let digits = 1 + (r % 9) as usize;
        let point = (r >> 8) as usize % (digits + 2);
        word.clear();
        if r >> 20 & 1 == 1 {
            word.push(b'-');
        }
        for k in 0..digits {
            if k == point {
                word.push(b'.');
            }
            word.push(b'0' + (next() % 10) as u8);
        }
        fast += check(&word) as u32;
    }
    // Words of at most 7 digits (7 of the 9 lengths) take the fast path.
    assert!(fast > 140_000, "{fast}");
}

use super::*;

/// Parses `text` line by line and in chunks of every size `sizes` gives, and checks
/// that every chunked parse gives the same mesh or the same error.
fn check_chunked(text: &[u8], max_triangles: usize, sizes: impl Iterator<Item = usize>) {
    let origin = Path::new("m.obj");
    let lines = parse_in_chunks(text, origin, max_triangles, None);
    for size in sizes {
        let chunked = parse_in_chunks(text, origin, max_triangles, Some(size));
        assert_eq!(
            chunked,
            lines,
            "chunks of {size} bytes of\n{}",
            String::from_utf8_lossy(text)
        );
    }
}

/// Every chunk size from 1 byte to the whole text.
fn every_size(text: &str, max_triangles: usize) -> Result<TriangleMesh, ObjError> {
    check_chunked(text.as_bytes(), max_triangles, 0..=text.len() + 1);
    parse_in_chunks(text.as_bytes(), Path::new("m.obj"), max_triangles, None)
}

/// Small texts, accepted and rejected, in chunks of every size.
#[test]
fn chunks_read_what_lines_read() {
    let accepted = [
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        // Negative indices, quads, comments, no newline at the end.
        "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n# two\nv 0 0 1\nf 1 -1 2",
        // Normals on every corner, with the positions' indices and not.
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nvn 1 0 0\nf 1//1 2//2 3//3\nf 1//3 3//2 2//1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nvn 1 0 0\nf 1//1 2//2 3//3\nf -3//-1 -1//-2 -2//-3\n",
        // Normals on some corners only, texture coordinates, CRLF line ends.
        "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nvn 0 0 1\r\nf 1/1/1 2/1/1 3/1/1\r\nf 1 2/1 3//1\r\n",
        "v 0 0 0\r\nvn 0 0 1\r\nv 1 0 0\r\nv 0 1 0\r\nf 1//1 2 3//1\r\nv 1 1 0\r\nf 2//1 4//1 3//1",
        // Colours, w, lines, points and other statements.
        "o a\nv 0 0 0 1 0 0\nv 2 0 0 2\ng b\nv 0 1 0\nusemtl m\nl 1 2\nf 1\nf 1 2 3\n\n\n",
    ];
    for text in accepted {
        assert!(every_size(text, 100).is_ok(), "{text}");
    }
    let rejected = [
        // An error on the first, a middle and the last line.
        "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 3/4/5/6",
        // Indices to later vertices, normals and texture coordinates; index 0.
        "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\nvn 0 0 1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\nvt 0 0\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\nv 1 1 0\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 0 1 2\n",
        // Within one line: the first failing corner, and its parts in order.
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 9 x\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/9/x 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2/1/x 3\nf 9 1 2\n",
        // No faces.
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        "",
        "\n",
    ];
    for text in rejected {
        assert!(every_size(text, 100).is_err(), "{text}");
    }
    // Too many triangles: in one quad, over several faces, in a huge face.
    let many =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 4\nf 1 2 3\nf 1 2 3 4 1 2 3 4\n";
    for max in 0..8 {
        let _ = every_size(many, max);
    }
    let late = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nf 1 2 3\nf 1 2 x\n";
    assert!(every_size(late, 1).is_err());
}

/// Every OBJ file of the repository and the fuzz corpus, in chunks of many sizes.
#[test]
fn chunks_read_the_shipped_files_as_lines_do() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    let mut folders = vec![
        root.join("scenes"),
        root.join("tests"),
        root.join("fuzz/corpus/obj"),
    ];
    while let Some(folder) = folders.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "obj")
                || path.starts_with(root.join("fuzz/corpus/obj"))
            {
                files.push(path);
            }
        }
    }
    assert!(files.len() > 10, "found {files:?}");
    for path in files {
        let text = std::fs::read(&path).unwrap_or_default();
        let len = text.len();
        let sizes = (1..64).chain([100, 1000, 10_000, len / 3, len / 2, len]);
        check_chunked(&text, 100_000, sizes.clone());
        check_chunked(&text, 10, sizes);
    }
}

/// Checks and times the parse of a large file: `cargo test --release -p lumen-scene -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn time_a_large_file() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bench/blob_n289_s12345.obj");
    let Ok(bytes) = std::fs::read(&path) else {
        return;
    };
    let lines = parse_in_chunks(&bytes, &path, 10_000_000, None);
    assert!(lines.is_ok());
    assert!(parse_in_chunks(&bytes, &path, 10_000_000, Some(CHUNK_BYTES)) == lines);
    for chunk_bytes in [None, Some(CHUNK_BYTES)] {
        let mut times = Vec::new();
        for _ in 0..5 {
            let start = std::time::Instant::now();
            let mesh = parse_in_chunks(&bytes, &path, 10_000_000, chunk_bytes);
            times.push(start.elapsed());
            assert!(mesh.is_ok());
        }
        times.sort();
        println!("{chunk_bytes:?}: median {:?} of {times:?}", times[2]);
    }
}
