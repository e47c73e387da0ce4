//! End-to-end tests of the report writer (issue 16, items 1, 2 and 6): the real binary on real
//! study and data files in a scratch project folder. Each failure the fault campaign found is
//! reproduced here first: a data CSV inside the report folder deleted by a re-run, a symlink
//! replaced by a deep copy, a dangling or looping link failing every re-run, a FIFO hanging the
//! run, `ricochet report .` failing with "File name too long", stale `.NAME.tmp-*` /
//! `.NAME.old-*` folders never cleaned, study names and `[outputs]` folders that write outside
//! `reports/`, and Markdown reports that carry hostile text raw.

use serde_json::Value;
use std::fs;
use std::os::unix::fs::{symlink, FileTypeExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs the binary in `cwd`, killing it (and failing the test) after 60 s: a hang is a failure.
fn ricochet(args: &[&str], cwd: &Path) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait works").is_some() {
            return child.wait_with_output().expect("output is read");
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let o = child.wait_with_output().expect("output is read");
            panic!(
                "ricochet {args:?} hung for 60 s\n{}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_exit(o: &Output, code: i32, what: &str) {
    assert_eq!(
        o.status.code(),
        Some(code),
        "{what}: expected exit {code}\nstdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        stderr(o)
    );
}

/// A scratch project: the paper's Table 6 data and a study reading it (`data` relative to the
/// study file).
struct Project {
    _tmp: tempfile::TempDir,
    root: PathBuf,
}

const TABLE6: &str = "datasets/paper_table6_l9.csv";

fn study_text(name: &str, data: &str, extra: &str) -> String {
    format!(
        "[study]\nname = {name}\ntitle = \"Table 6\"\n\n[design]\narray = \"L9\"\n\n\
         [[factor]]\nname = \"nose\"\nlevels = [\"conical\", \"hemispherical\", \"ogive\"]\n\n\
         [[factor]]\nname = \"material\"\nlevels = [\"aluminum alloy\", \"35CrMnSi\", \"tungsten alloy\"]\n\n\
         [[factor]]\nname = \"velocity_m_s\"\nlevels = [800, 900, 1000]\n\n\
         [response]\nsource = \"column\"\ndata = \"{data}\"\ncolumn = \"ricochet_angle_deg\"\n{extra}"
    )
}

impl Project {
    fn new() -> Project {
        let tmp = tempfile::tempdir().unwrap();
        // Deep enough that a name climbing four folders up still lands in the scratch folder.
        let root = tmp.path().canonicalize().unwrap().join("a/b/c/proj");
        fs::create_dir_all(&root).unwrap();
        fs::copy(repo(TABLE6), root.join("table6.csv")).unwrap();
        Project { _tmp: tmp, root }
    }

    fn study(&self, file: &str, text: &str) -> PathBuf {
        let p = self.root.join(file);
        fs::write(&p, text).unwrap();
        p
    }

    fn run(&self, args: &[&str]) -> Output {
        ricochet(args, &self.root)
    }

    /// Runs the default study file `s.toml` into `out` and checks it succeeded.
    fn run_ok(&self, study: &Path, out: &Path) {
        let o = self.run(&[
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_exit(&o, 0, "run");
    }
}

fn results(dir: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

/// Hidden siblings of `dir` (the writer's temporary and old folders).
fn hidden_siblings(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    v.sort();
    v
}

#[test]
fn results_json_lists_the_files_the_writer_wrote() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    let manifest: Vec<String> = results(&out)["manifest"]
        .as_array()
        .expect("results.json has a manifest list")
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let mut on_disk: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut listed = manifest.clone();
    listed.sort();
    assert_eq!(
        listed, on_disk,
        "the manifest lists exactly the files written"
    );
    for f in ["report.html", "report.md", "results.json"] {
        assert!(manifest.iter().any(|m| m == f), "{f} not in {manifest:?}");
    }
}

#[test]
fn a_data_csv_inside_the_report_folder_is_refused_and_kept() {
    let p = Project::new();
    let out = p.root.join("out");
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    p.run_ok(&s, &out);
    // The data moves into the report folder, the study reads it there, and the run writes there.
    fs::rename(p.root.join("table6.csv"), out.join("table6.csv")).unwrap();
    let s = p.study("s.toml", &study_text("\"t6\"", "out/table6.csv", ""));
    let before = fs::read(out.join("results.json")).unwrap();
    let o = p.run(&["run", "s.toml", "--out", "out"]);
    assert_exit(&o, 2, "data inside the report folder");
    let e = stderr(&o);
    assert!(e.contains("table6.csv"), "{e}");
    assert!(out.join("table6.csv").is_file(), "the data file is gone");
    assert_eq!(fs::read(out.join("results.json")).unwrap(), before);
    // The same in a sub-folder of the report folder, and with the study file itself there.
    fs::create_dir(out.join("raw")).unwrap();
    fs::rename(out.join("table6.csv"), out.join("raw").join("table6.csv")).unwrap();
    p.study("s.toml", &study_text("\"t6\"", "out/raw/table6.csv", ""));
    let o = p.run(&["run", s.to_str().unwrap(), "--out", "out"]);
    assert_exit(&o, 2, "data in a sub-folder of the report folder");
    assert!(out.join("raw").join("table6.csv").is_file());
    let inside = out.join("s.toml");
    fs::write(&inside, study_text("\"t6\"", "raw/table6.csv", "")).unwrap();
    let o = p.run(&["run", inside.to_str().unwrap(), "--out", "out"]);
    assert_exit(&o, 2, "the study file inside the report folder");
    assert!(stderr(&o).contains("s.toml"), "{}", stderr(&o));
    assert!(inside.is_file());
}

#[test]
fn a_persons_files_stay_and_only_the_writers_files_are_replaced() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    // A person's own CSV and SVG (kinds a report also writes) and a folder of photos.
    fs::write(out.join("my_shots.csv"), "shot,v\n1,900\n").unwrap();
    fs::write(out.join("sketch.svg"), "<svg/>").unwrap();
    fs::create_dir(out.join("photos")).unwrap();
    fs::write(out.join("photos").join("s4.jpg"), [0xff, 0xd8]).unwrap();
    // A file the writer wrote last time and no longer writes goes.
    let mut r = results(&out);
    r["manifest"]
        .as_array_mut()
        .unwrap()
        .push(Value::from("stale_figure.svg"));
    fs::write(
        out.join("results.json"),
        serde_json::to_vec_pretty(&r).unwrap(),
    )
    .unwrap();
    fs::write(out.join("stale_figure.svg"), "<svg/>").unwrap();
    p.run_ok(&s, &out);
    assert_eq!(
        fs::read_to_string(out.join("my_shots.csv")).unwrap(),
        "shot,v\n1,900\n"
    );
    assert_eq!(
        fs::read_to_string(out.join("sketch.svg")).unwrap(),
        "<svg/>"
    );
    assert_eq!(
        fs::read(out.join("photos").join("s4.jpg")).unwrap(),
        [0xff, 0xd8]
    );
    assert!(!out.join("stale_figure.svg").exists());
    let manifest = results(&out)["manifest"].to_string();
    assert!(!manifest.contains("my_shots.csv"), "{manifest}");
    assert_eq!(hidden_siblings(&out), Vec::<String>::new());
}

#[test]
fn symlinks_stay_links_and_are_never_followed() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    let big = p.root.join("big");
    fs::create_dir(&big).unwrap();
    fs::write(big.join("inside.txt"), "x").unwrap();
    symlink(&big, out.join("to_folder")).unwrap();
    symlink(big.join("inside.txt"), out.join("to_file.csv")).unwrap();
    symlink(p.root.join("nothing-here"), out.join("dangling")).unwrap();
    symlink("loop", out.join("loop")).unwrap();
    symlink("/", out.join("root")).unwrap();
    for round in 0..2 {
        let o = p.run(&["run", "s.toml", "--out", "out", "--quiet"]);
        assert_exit(&o, 0, &format!("re-run {round} with links in the folder"));
        for (link, target) in [
            ("to_folder", big.clone()),
            ("to_file.csv", big.join("inside.txt")),
            ("dangling", p.root.join("nothing-here")),
            ("loop", PathBuf::from("loop")),
            ("root", PathBuf::from("/")),
        ] {
            let m = fs::symlink_metadata(out.join(link)).unwrap();
            assert!(m.file_type().is_symlink(), "{link} is no longer a link");
            assert_eq!(fs::read_link(out.join(link)).unwrap(), target);
        }
    }
    assert_eq!(fs::read_to_string(big.join("inside.txt")).unwrap(), "x");
    assert_eq!(fs::read_dir(&big).unwrap().count(), 1);
}

fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().expect("mkfifo runs");
    assert!(st.success());
}

#[test]
fn a_fifo_in_the_report_folder_is_refused_before_any_work() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    let before = fs::read(out.join("results.json")).unwrap();
    mkfifo(&out.join("pipe"));
    let o = p.run(&["run", "s.toml", "--out", "out"]);
    assert_exit(&o, 2, "a FIFO in the report folder");
    let e = stderr(&o);
    assert!(e.contains("pipe") && e.contains("FIFO"), "{e}");
    assert_eq!(fs::read(out.join("results.json")).unwrap(), before);
    assert!(fs::symlink_metadata(out.join("pipe"))
        .unwrap()
        .file_type()
        .is_fifo());
    // `report` refuses it the same way; in a sub-folder too.
    let o = p.run(&["report", "out"]);
    assert_exit(&o, 2, "report with a FIFO in the folder");
    fs::remove_file(out.join("pipe")).unwrap();
    fs::create_dir(out.join("sub")).unwrap();
    mkfifo(&out.join("sub").join("deep_pipe"));
    let o = p.run(&["run", "s.toml", "--out", "out"]);
    assert_exit(&o, 2, "a FIFO in a sub-folder");
    assert!(stderr(&o).contains("deep_pipe"), "{}", stderr(&o));
    assert_eq!(hidden_siblings(&out), Vec::<String>::new());
}

#[test]
fn report_dot_works_from_inside_the_report_folder() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    fs::write(out.join("notes.txt"), "keep me").unwrap();
    let before = fs::read(out.join("results.json")).unwrap();
    fs::remove_file(out.join("report.md")).unwrap();
    let o = ricochet(&["report", ".", "--quiet"], &out);
    assert_exit(&o, 0, "report . inside the folder");
    assert!(out.join("report.md").is_file());
    assert_eq!(fs::read(out.join("results.json")).unwrap(), before);
    assert_eq!(
        fs::read_to_string(out.join("notes.txt")).unwrap(),
        "keep me"
    );
    assert_eq!(hidden_siblings(&out), Vec::<String>::new());
    // `report` from the parent with a trailing slash, and `..` from a sub-folder.
    let o = p.run(&["report", "out/", "--quiet"]);
    assert_exit(&o, 0, "report out/");
    fs::create_dir(out.join("sub")).unwrap();
    let o = ricochet(&["report", "..", "--quiet"], &out.join("sub"));
    assert_exit(&o, 0, "report .. from a sub-folder");
    assert!(out.join("sub").is_dir());
    assert_eq!(hidden_siblings(&out), Vec::<String>::new());
}

/// A pid no process can have: above Linux's largest `pid_max` (2^22).
const DEAD_PID: u32 = 4_194_305;

#[test]
fn stale_folders_of_killed_runs_are_cleaned_and_nothing_else() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    let manifest: Vec<String> = results(&out)["manifest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    // A killed run's half-filled temporary folder: the writer's results.json and some files.
    let tmp = p.root.join(format!(".out.tmp-{DEAD_PID}-1"));
    fs::create_dir(&tmp).unwrap();
    for f in &manifest[..3] {
        fs::copy(out.join(f), tmp.join(f)).unwrap();
    }
    fs::copy(out.join("results.json"), tmp.join("results.json")).unwrap();
    // A killed run's old folder: the previous report with a person's notes still in it.
    let old = p.root.join(format!(".out.old-{DEAD_PID}-2"));
    fs::create_dir(&old).unwrap();
    for f in &manifest {
        fs::copy(out.join(f), old.join(f)).unwrap();
    }
    fs::write(old.join("notes.txt"), "from the killed run").unwrap();
    // Not clearly the writer's: no marker, a live owner (pid 1), another report's name.
    let unmarked = p.root.join(format!(".out.tmp-{DEAD_PID}-3"));
    fs::create_dir(&unmarked).unwrap();
    fs::write(unmarked.join("precious.txt"), "x").unwrap();
    let alive = p.root.join(".out.old-1-4");
    fs::create_dir(&alive).unwrap();
    fs::copy(out.join("results.json"), alive.join("results.json")).unwrap();
    let other = p.root.join(format!(".outer.tmp-{DEAD_PID}-5"));
    fs::create_dir(&other).unwrap();
    fs::copy(out.join("results.json"), other.join("results.json")).unwrap();

    p.run_ok(&s, &out);
    assert!(!tmp.exists(), "stale temporary folder left");
    assert!(!old.exists(), "stale old folder left");
    assert_eq!(
        fs::read_to_string(out.join("notes.txt")).unwrap(),
        "from the killed run",
        "a person's file in a stale old folder comes back into the report folder"
    );
    assert!(unmarked.join("precious.txt").is_file());
    assert!(alive.join("results.json").is_file());
    assert!(other.join("results.json").is_file());
}

#[test]
fn a_study_name_must_be_one_path_component() {
    let p = Project::new();
    let absolute = format!("\"{}\"", p.root.join("abs").display());
    for (i, name) in [
        "\"../../../../x\"",
        absolute.as_str(),
        "\"a/b\"",
        "'a\\b'",
        "\"..\"",
        "\".\"",
        "\"\"",
        "\"a\\u0000b\"",
        "\"bell\\u0007\"",
        "\"new\\nline\"",
    ]
    .iter()
    .enumerate()
    {
        let text = study_text(name, "table6.csv", "");
        let file = format!("bad{i}.toml");
        p.study(&file, &text);
        let o = p.run(&["run", &file]);
        assert_exit(&o, 2, &format!("name = {name}"));
        let e = stderr(&o);
        assert!(
            e.contains(&file) && e.contains("line 2") && e.contains("study.name"),
            "name = {name}: {e}"
        );
        // Refused with --out too: the name is recorded in the report.
        let o = p.run(&["run", &file, "--out", "elsewhere"]);
        assert_exit(&o, 2, &format!("name = {name} with --out"));
    }
    // Nothing was written anywhere in the project but the study files and the data.
    let mut left: Vec<String> = fs::read_dir(&p.root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".toml"))
        .collect();
    left.sort();
    assert_eq!(left, ["table6.csv"]);
    let a = p.root.ancestors().nth(3).unwrap();
    assert!(!a.join("x").exists(), "the name climbed out of reports/");
    // A name taken from the file stem is held to the same rule: `...toml` has the stem `..`.
    let text = study_text("\"x\"", "table6.csv", "").replace("name = \"x\"\n", "");
    p.study("...toml", &text);
    for args in [
        &["run", "...toml"][..],
        &["run", "...toml", "--out", "elsewhere"],
    ] {
        let o = p.run(args);
        assert_exit(&o, 2, "the stem ..");
        assert!(stderr(&o).contains("study.name"), "{}", stderr(&o));
    }
    assert!(!p.root.join("elsewhere").exists());
    // A plain name with dots and spaces is one component and fine.
    p.study("ok.toml", &study_text("\"t6 v1.2\"", "table6.csv", ""));
    let o = p.run(&["run", "ok.toml", "--quiet"]);
    assert_exit(&o, 0, "a plain name");
    assert!(p
        .root
        .join("reports")
        .join("t6 v1.2")
        .join("report.html")
        .is_file());
}

#[test]
fn outputs_folders_from_the_study_stay_under_reports() {
    let p = Project::new();
    let target = p.root.join("victim");
    fs::create_dir(&target).unwrap();
    fs::write(target.join("results.json"), "{}").unwrap();
    let victim = target.to_str().unwrap().to_string();
    for (i, dir) in [
        "../escape".to_string(),
        victim.clone(),
        "reports/../victim".to_string(),
        "reports".to_string(),
        "reports/".to_string(),
        "./victim".to_string(),
        "".to_string(),
    ]
    .iter()
    .enumerate()
    {
        let text = study_text(
            "\"t6\"",
            "table6.csv",
            &format!("\n[outputs]\ndir = \"{dir}\"\n"),
        );
        let file = format!("out{i}.toml");
        p.study(&file, &text);
        let o = p.run(&["run", &file]);
        assert_exit(&o, 2, &format!("[outputs] dir = {dir:?}"));
        let e = stderr(&o);
        let line = text.lines().position(|l| l.starts_with("dir =")).unwrap() + 1;
        assert!(
            e.contains(&file) && e.contains("outputs.dir") && e.contains(&format!("line {line}")),
            "{dir}: {e}"
        );
    }
    assert_eq!(
        fs::read_to_string(target.join("results.json")).unwrap(),
        "{}"
    );
    assert!(!p.root.parent().unwrap().join("escape").exists());
    // A link under reports/ that leads out of it is refused too.
    fs::create_dir(p.root.join("reports")).unwrap();
    symlink(&target, p.root.join("reports").join("link")).unwrap();
    let text = study_text(
        "\"t6\"",
        "table6.csv",
        "\n[outputs]\ndir = \"reports/link/x\"\n",
    );
    p.study("link.toml", &text);
    let o = p.run(&["run", "link.toml"]);
    assert_exit(&o, 2, "a link out of reports/");
    assert!(!target.join("x").exists());
    // Under reports/ is fine, and --out may go anywhere.
    let text = study_text(
        "\"t6\"",
        "table6.csv",
        "\n[outputs]\ndir = \"reports/sub/t6\"\n",
    );
    p.study("good.toml", &text);
    let o = p.run(&["run", "good.toml", "--quiet"]);
    assert_exit(&o, 0, "reports/sub/t6");
    assert!(p.root.join("reports/sub/t6/report.html").is_file());
    let anywhere = tempfile::tempdir().unwrap();
    let dest = anywhere.path().join("r");
    let o = p.run(&[
        "run",
        "good.toml",
        "--out",
        dest.to_str().unwrap(),
        "--quiet",
    ]);
    assert_exit(&o, 0, "--out anywhere");
    assert!(dest.join("report.html").is_file());
}

/// Hostile names and labels: every one would become HTML, a link, emphasis, a heading or a
/// table in a Markdown renderer if written raw. The escaped report.md was rendered with
/// cmark-gfm (Python `cmarkgfm`, GitHub's renderer, with its table and autolink extensions):
/// no `<script>`, `<img>`, `<a>`, `<em>`, `<strong>`, `<h1>` from the user's text and no extra
/// table; the assertions below check the same properties on the text itself.
#[test]
fn markdown_escapes_hostile_text() {
    let p = Project::new();
    let data = "a,b,y\n\
                \"<img src=x onerror=alert(1)>\",\"[click](https://evil.example)\",1\n\
                \"<img src=x onerror=alert(1)>\",\"**bold**|cell\",2\n\
                \"# heading\",\"[click](https://evil.example)\",3\n\
                \"# heading\",\"**bold**|cell\",5\n\
                \"<img src=x onerror=alert(1)>\",\"[click](https://evil.example)\",1.5\n\
                \"<img src=x onerror=alert(1)>\",\"**bold**|cell\",2.5\n\
                \"# heading\",\"[click](https://evil.example)\",3.5\n\
                \"# heading\",\"**bold**|cell\",4\n";
    fs::write(p.root.join("hostile.csv"), data).unwrap();
    let study = "[study]\nname = \"hostile\"\n\
        title = \"<script>alert(1)</script> _x_ `code` [t](javascript:alert(1))\"\n\
        description = \"line one\\n# not a heading\\n| a | b |\\n|---|---|\\n<b>raw</b> www.evil.example\"\n\
        [design]\narray = \"full\"\n\
        [[factor]]\nname = \"<i>A</i>|x\"\ncolumn = \"a\"\n\
        levels = [\"<img src=x onerror=alert(1)>\", \"# heading\"]\n\
        [[factor]]\nname = \"*B*_[1]\"\ncolumn = \"b\"\n\
        levels = [\"[click](https://evil.example)\", \"**bold**|cell\"]\n\
        [response]\nsource = \"column\"\ndata = \"hostile.csv\"\ncolumn = \"y\"\nname = \"y<br>\"\n";
    p.study("hostile.toml", study);
    let o = p.run(&["run", "hostile.toml", "--out", "rep", "--quiet"]);
    assert_exit(&o, 0, "hostile study");
    let md = fs::read_to_string(p.root.join("rep").join("report.md")).unwrap();
    // No raw HTML at all: report.md writes no tag of its own.
    assert!(!md.contains('<'), "raw < in report.md:\n{md}");
    // No link or image syntax but the figures': every [ is escaped unless it opens ![.
    for (i, _) in md.match_indices('[') {
        let before = &md[..i];
        assert!(
            before.ends_with('\\') || before.ends_with('!'),
            "unescaped [ at {i}: {}",
            &md[i.saturating_sub(40)..(i + 40).min(md.len())]
        );
    }
    // No emphasis or code from the user's text.
    for hostile in ["**bold**", "_x_", "`code`", "*B*"] {
        assert!(!md.contains(hostile), "{hostile} raw in report.md");
    }
    // No autolink: the scheme's colon and the www's dot are escaped.
    assert!(!md.contains("https://") && !md.contains("www.evil"), "{md}");
    // Headings are only the report's own: no line starts a heading with the user's text.
    for line in md.lines() {
        assert!(
            !line.starts_with("# heading") && !line.starts_with("# not a heading"),
            "a heading from the user's text: {line}"
        );
    }
    assert!(md.contains("line one # not a heading") || md.contains("line one \\# not a heading"));
    // A table row from the description or a level label would start with `|` at line start in
    // a paragraph; every user | is escaped.
    assert!(md.contains("\\*\\*bold\\*\\*\\|cell"), "{md}");
    assert!(!md.contains("|---|---|\n<b>"));
}

/// Runs killed (SIGKILL) at moments spread over a whole run: after every kill the report folder
/// is there with a whole `results.json` and a person's notes are in it or in a leftover folder
/// of the killed run; the next run then leaves no leftover and the notes in the folder.
#[test]
fn killed_runs_never_lose_the_report_or_a_persons_file() {
    let p = Project::new();
    let s = p.study("s.toml", &study_text("\"t6\"", "table6.csv", ""));
    let out = p.root.join("out");
    p.run_ok(&s, &out);
    fs::write(out.join("notes.txt"), "mine").unwrap();
    // How long a whole run takes here, to spread the kills over it.
    let start = Instant::now();
    p.run_ok(&s, &out);
    let whole = start.elapsed();
    for i in 0..16u32 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
            .args(["run", "s.toml", "--out", "out", "--quiet"])
            .current_dir(&p.root)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(whole * i / 12);
        let _ = child.kill();
        let _ = child.wait();
        let r: Value = serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap())
            .unwrap_or_else(|e| panic!("kill {i}: results.json is not whole: {e}"));
        assert!(r["manifest"].is_array(), "kill {i}");
        let in_leftover = hidden_siblings(&out)
            .iter()
            .any(|h| p.root.join(h).join("notes.txt").is_file());
        assert!(
            out.join("notes.txt").is_file() || in_leftover,
            "kill {i}: the notes are gone"
        );
    }
    p.run_ok(&s, &out);
    assert_eq!(hidden_siblings(&out), Vec::<String>::new());
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
}
