//! The log's attachments and provenance as a user meets them through the binary: `learn` attaches each
//! generation's best controller (the run directory's `gen-NNN.json`, byte for byte), the last population and the
//! final FLL, and its metadata says the commit, the command line and the behaviours' hash; `review` lists them,
//! `review --extract` writes one out (to standard output or a new file, never over an existing one), and a
//! killed learning's log still lists the attachments of its finished generations.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use robot_review::Review;

/// A short learning of both behaviours: population 2, two generations of runs of at most 2 s, in-process.
const SMALL: &[&str] = &[
    "--quiet",
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--in-process",
    "--seed",
    "5",
    "--population",
    "2",
    "--generations",
    "2",
    "--max-run-time",
    "2",
];

fn robot_client(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs")
}

/// A directory under the system's temporary directory, empty.
fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "robot-cli-attachments-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the small learning into `out` and returns its command line's arguments after the program.
fn learn(out: &Path) -> Vec<String> {
    let mut args: Vec<String> = vec!["learn".to_owned()];
    args.extend(SMALL.iter().map(|s| (*s).to_owned()));
    args.extend(["--out".to_owned(), out.to_str().unwrap().to_owned()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let output = robot_client(&refs);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    args
}

/// The names every finished generation's best controller has, as the run directory names its files.
const GENERATION_FILES: [&str; 4] = [
    "ball_chasing/gen-000.json",
    "ball_chasing/gen-001.json",
    "position_reaching/gen-000.json",
    "position_reaching/gen-001.json",
];

#[test]
fn the_log_holds_the_controllers_and_the_provenance_and_review_extracts_them() {
    let out = fresh_dir("whole");
    let args = learn(&out);
    let log = out.join("log.mcap");
    let review = Review::read(&log).unwrap();

    // Provenance: the command line as run, the commit as git says it now (the build script reruns when HEAD
    // moves), the behaviours' hash.
    let words: Vec<String> = serde_json::from_str(&review.metadata["command_line"]).unwrap();
    assert_eq!(words[0], env!("CARGO_BIN_EXE_robot-client"));
    assert_eq!(words[1..], args[..]);
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|output| output.status.success())
        .map(|output| String::from_utf8(output.stdout).unwrap().trim().to_owned());
    let commit = &review.metadata["commit"];
    match head {
        Some(head) => assert!(
            commit == &head || commit == &format!("{head}-dirty"),
            "{commit} is HEAD {head}"
        ),
        None => assert_eq!(commit, "unknown"),
    }
    assert_eq!(review.metadata["behaviours_fnv1a64"].len(), 16);

    // The listing.
    let listed = robot_client(&["review", log.to_str().unwrap()]);
    assert!(listed.status.success());
    let listing = String::from_utf8(listed.stdout).unwrap();
    assert!(
        listing.contains(&format!("commit        {commit}")),
        "{listing}"
    );
    assert!(
        listing.contains("--population 2 --generations 2"),
        "{listing}"
    );
    for name in GENERATION_FILES
        .iter()
        .chain(&["ball_chasing/population.json", "ball_chasing/best.fll"])
    {
        assert!(listing.contains(name), "{name} listed: {listing}");
    }

    // Each generation's attachment is the run directory's controller file, byte for byte, and loads as one.
    for name in GENERATION_FILES {
        let extracted = robot_client(&["review", log.to_str().unwrap(), "--extract", name]);
        assert!(extracted.status.success());
        let file = std::fs::read(out.join(name)).unwrap();
        assert_eq!(extracted.stdout, file, "{name}: the run directory's bytes");
        fuzzy::Controller::from_json(std::str::from_utf8(&extracted.stdout).unwrap())
            .expect("the attachment loads as a controller");
    }
    let fll = robot_client(&[
        "review",
        log.to_str().unwrap(),
        "--extract",
        "ball_chasing/best.fll",
    ]);
    assert!(fll.status.success());
    let last = fuzzy::Controller::from_json(
        &std::fs::read_to_string(out.join("ball_chasing/gen-001.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        String::from_utf8(fll.stdout).unwrap(),
        last.to_fll("ball_chasing_gen_001"),
        "the final FLL is the last generation's best"
    );

    // --out writes a new file, and refuses one that exists, leaving it as it was.
    let target = out.join("extracted.json");
    let extract_to = |target: &Path| {
        robot_client(&[
            "review",
            log.to_str().unwrap(),
            "--extract",
            GENERATION_FILES[1],
            "--out",
            target.to_str().unwrap(),
        ])
    };
    assert!(extract_to(&target).status.success());
    assert_eq!(
        std::fs::read(&target).unwrap(),
        std::fs::read(out.join(GENERATION_FILES[1])).unwrap()
    );
    std::fs::write(&target, "mine").unwrap();
    let refused = extract_to(&target);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("exists already"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "mine");

    // A name the log does not hold is an error listing what it holds.
    let missing = robot_client(&["review", log.to_str().unwrap(), "--extract", "nope.json"]);
    assert!(!missing.status.success());
    let stderr = String::from_utf8_lossy(&missing.stderr);
    assert!(
        stderr.contains("no attachment `nope.json`") && stderr.contains(GENERATION_FILES[0]),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_killed_learnings_log_still_lists_its_finished_generations_controllers() {
    let out = fresh_dir("killed");
    learn(&out);
    let bytes = std::fs::read(out.join("log.mcap")).unwrap();
    // The attachments come in the order the generations closed, the two behaviours alternating.
    let whole = Review::from_bytes(Path::new("whole.mcap"), &bytes).unwrap();
    let third = whole
        .attachments
        .iter()
        .position(|a| a.name.ends_with("gen-001.json"))
        .unwrap();
    assert_eq!(third, 2, "the third attachment is a generation 1's best");
    let cut_path = out.join("killed.mcap");
    // Cut the file inside the fourth attachment's record (at its name, whose first occurrence is there: the
    // chunks are compressed, the attachment index comes later), as a learning killed while writing it would.
    let fourth = whole.attachments[3].name.as_bytes();
    let at = bytes
        .windows(fourth.len())
        .position(|window| window == fourth)
        .unwrap();
    std::fs::write(&cut_path, &bytes[..at]).unwrap();
    let listed = robot_client(&["review", cut_path.to_str().unwrap()]);
    assert!(listed.status.success());
    let listing = String::from_utf8(listed.stdout).unwrap();
    assert!(listing.contains("read sequentially"), "{listing}");
    for attachment in &whole.attachments[..3] {
        assert!(
            listing.contains(&attachment.name),
            "{} listed: {listing}",
            attachment.name
        );
    }
    assert!(!listing.contains(&whole.attachments[3].name), "{listing}");
    let extracted = robot_client(&[
        "review",
        cut_path.to_str().unwrap(),
        "--extract",
        &whole.attachments[2].name,
    ]);
    assert!(extracted.status.success());
    assert_eq!(extracted.stdout, whole.attachments[2].data);
    let _ = std::fs::remove_dir_all(&out);
}
