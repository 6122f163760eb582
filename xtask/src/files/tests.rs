//! Tests of the atomic writes.

use super::*;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("visuomotor-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

#[test]
fn several_files_are_written_at_once_and_no_temporary_file_is_left() {
    let dir = folder("all");
    let (a, b, c) = (dir.join("a.txt"), dir.join("b.txt"), dir.join("c.txt"));
    std::fs::write(&b, "old").unwrap();
    write_atomic_all(&[(&a, b"one"), (&b, b"two"), (&c, b"")]).unwrap();
    assert_eq!(names(&dir), ["a.txt", "b.txt", "c.txt"]);
    assert_eq!(std::fs::read_to_string(&b).unwrap(), "two", "replaced");
    write_atomic(&a, b"again").unwrap();
    assert_eq!(std::fs::read_to_string(&a).unwrap(), "again");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn if_one_file_cannot_be_written_none_is_and_nothing_is_left_behind() {
    let dir = folder("none");
    let (a, missing) = (dir.join("a.txt"), dir.join("no-such-folder").join("b.txt"));
    let result = write_atomic_all(&[(&a, b"one"), (&missing, b"two")]);
    assert!(matches!(&result, Err(Failure::Other(e)) if e.contains("no-such-folder")), "{result:?}");
    assert!(names(&dir).is_empty(), "{:?}", names(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}
