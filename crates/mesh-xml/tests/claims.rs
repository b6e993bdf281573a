//! Inputs that claim more than they hold fail fast, without allocating what
//! they claim. The format declares no counts, so a claim is either a file's
//! size (refused from its metadata above `MAX_FILE_BYTES`) or an index that
//! names a vertex the file does not have; every list the loader allocates is
//! bounded by the bytes actually present. A counting allocator measures it.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use farol_mesh_xml::{ErrorKind, MAX_FILE_BYTES, load_document, parse_document};

/// Tracks the live and the peak heap bytes of the whole test binary.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        // SAFETY: the caller's layout, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The tests of this file measure one at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Runs `f`; returns its result and the peak heap growth while it ran.
fn peak_growth<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let out = f();
    (out, PEAK.load(Ordering::SeqCst).saturating_sub(base))
}

fn triangle(indices: &str) -> String {
    format!(
        "<mesh><buffers><buffer><material><color>1,1,1,1</color></material>\
         <indices>{indices}</indices><coords>0,0,0,1,0,0,0,1,0</coords>\
         </buffer></buffers></mesh>"
    )
}

#[test]
fn an_index_naming_a_billion_vertices_is_refused_without_allocating_them() {
    let _one = ONE_AT_A_TIME.lock().unwrap();
    for (value, text) in [
        (999_999_999_u32, triangle("0,1,999999999")),
        (u32::MAX, triangle("0,1,4294967295")),
    ] {
        let (result, peak) = peak_growth(|| parse_document(&text, Path::new("claims.msh.xml")));
        let e = result.unwrap_err();
        assert!(
            matches!(e.kind, ErrorKind::IndexOutOfRange { value: v, vertices: 3, .. } if v == value),
            "{e}"
        );
        assert!(e.to_string().contains(&value.to_string()), "{e}");
        assert!(
            peak < 64 << 10,
            "refusing a {}-byte file allocated {peak} bytes",
            text.len()
        );
        println!("{e} (peak heap {peak} bytes)");
    }
    // An index past u32 is a bad number, not a wrapped one.
    let e = parse_document(&triangle("0,1,4294967296"), Path::new("claims.msh.xml")).unwrap_err();
    assert!(
        matches!(e.kind, ErrorKind::BadNumber { index: 2, .. }),
        "{e}"
    );
}

#[test]
fn a_two_gigabyte_file_is_refused_from_its_size() {
    let _one = ONE_AT_A_TIME.lock().unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("two-gigabytes.msh.xml");
    // Sparse: no disk space is used, and nothing is read.
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(2 << 30).unwrap();
    drop(file);
    let t = Instant::now();
    let (result, peak) = peak_growth(|| load_document(&path));
    let elapsed = t.elapsed();
    std::fs::remove_file(&path).unwrap();
    let e = result.unwrap_err();
    assert!(
        matches!(e.kind, ErrorKind::TooLarge { bytes: Some(b), limit } if b == 2 << 30 && limit == MAX_FILE_BYTES),
        "{e}"
    );
    assert!(e.to_string().contains("two-gigabytes.msh.xml"), "{e}");
    assert!(peak < 64 << 10, "refusing it allocated {peak} bytes");
    println!("{e} ({elapsed:?}, peak heap {peak} bytes)");
}

#[test]
fn a_valid_file_allocates_about_what_it_holds() {
    let _one = ONE_AT_A_TIME.lock().unwrap();
    let text = farol_mesh_xml::synthetic::course_bunny_sized();
    let (doc, peak) = peak_growth(|| parse_document(&text, Path::new("bunny.msh.xml")).unwrap());
    let b = &doc.buffers[0];
    let optional = |l: &Option<Vec<f32>>| l.as_ref().map_or(0, Vec::len);
    let held =
        4 * (b.coords.len() + optional(&b.normals) + optional(&b.texcoords) + b.indices.len());
    println!(
        "{} bytes of text, {held} bytes of lists, peak heap {peak} bytes ({:.2}× the text)",
        text.len(),
        peak as f64 / text.len() as f64
    );
    assert!(held > text.len() / 4, "the file's lists were parsed");
    // Lists are reserved from the length of their own text, so the peak stays
    // below the size of the input (0.66× when this was written).
    assert!(
        peak < text.len(),
        "parsing {} bytes peaked at {peak} bytes",
        text.len()
    );
}
