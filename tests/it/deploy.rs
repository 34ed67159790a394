//! Issue 29 item 6: the Kubernetes manifests of `deploy/kubernetes/`.
//!
//! TEST GOAL: the Indexed Job (`shards.yaml`), the merge Job (`merge.yaml`) and the volume
//! claim (`pvc.yaml`) are valid YAML whose fields make the shards run and merge cleanly —
//! `completionMode: Indexed`; `completions` = the pods' SHARDS = the N of `--shard auto/N`;
//! `parallelism` in 1..=N; `restartPolicy: Never` (required by `backoffLimitPerIndex` and
//! `podFailurePolicy`); exit code 2 (bad input) failing the index without retry; the index
//! variable Kubernetes sets in an Indexed Job's pods, `JOB_COMPLETION_INDEX`, being the one
//! spancheck reads, and not overridden in the pods' environment; one image and one
//! ReadWriteMany claim mounted at the working directory for both Jobs; the merge reading the
//! directory the shards write — and the pods' commands work: run as Kubernetes runs them
//! (`/bin/sh -c` with the Job's environment and JOB_COMPLETION_INDEX = 0…N−1, in a directory
//! laid out like the volume), then the merge Job's command, they give the unsharded run's
//! `results.json`, CSVs and report byte for byte and its exit status.
//!
//! Not emulated: scheduling, retries, the volume itself. `.ci/slurm-test` runs the Slurm
//! scripts of `deploy/slurm/` on a real (single-node) cluster.
//!
//! Sources: Kubernetes documentation, "Jobs" (completion mode Indexed: the index is in the
//! annotation batch.kubernetes.io/job-completion-index and the environment variable
//! JOB_COMPLETION_INDEX; backoffLimitPerIndex and podFailurePolicy need restartPolicy Never).

use std::path::{Path, PathBuf};
use std::process::Command;

use yaml_rust2::{Yaml, YamlLoader};

use crate::common::repo;

const SHARDS_YAML: &str = "deploy/kubernetes/shards.yaml";
const MERGE_YAML: &str = "deploy/kubernetes/merge.yaml";
const PVC_YAML: &str = "deploy/kubernetes/pvc.yaml";

/// The single YAML document of `rel`.
fn load(rel: &str) -> Yaml {
    let text = std::fs::read_to_string(repo(rel)).unwrap();
    let mut docs = YamlLoader::load_from_str(&text).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!(docs.len(), 1, "{rel}: expected one YAML document");
    docs.remove(0)
}

/// The node at the dotted `path` (`spec.template.spec`; a number indexes a list); panics
/// naming the file and the path when it is absent.
fn at<'a>(doc: &'a Yaml, file: &str, path: &str) -> &'a Yaml {
    let mut node = doc;
    for key in path.split('.') {
        node = match key.parse::<usize>() {
            Ok(i) => &node[i],
            Err(_) => &node[key],
        };
        assert!(!node.is_badvalue(), "{file}: no {path}");
    }
    node
}

fn str_at<'a>(doc: &'a Yaml, file: &str, path: &str) -> &'a str {
    at(doc, file, path)
        .as_str()
        .unwrap_or_else(|| panic!("{file}: {path} is not a string"))
}

fn int_at(doc: &Yaml, file: &str, path: &str) -> i64 {
    at(doc, file, path)
        .as_i64()
        .unwrap_or_else(|| panic!("{file}: {path} is not an integer"))
}

fn strings(node: &Yaml, file: &str, what: &str) -> Vec<String> {
    node.as_vec()
        .unwrap_or_else(|| panic!("{file}: {what} is not a list"))
        .iter()
        .map(|v| match v {
            Yaml::String(s) => s.clone(),
            Yaml::Integer(i) => i.to_string(),
            _ => panic!("{file}: {what} has a non-scalar entry"),
        })
        .collect()
}

/// The Job's only container.
fn container<'a>(job: &'a Yaml, file: &str) -> &'a Yaml {
    let list = at(job, file, "spec.template.spec.containers");
    assert_eq!(
        list.as_vec().map(Vec::len),
        Some(1),
        "{file}: expected one container"
    );
    &list[0]
}

/// The container's `env` entries with a literal `value`, and the names of all entries.
fn env(c: &Yaml, file: &str) -> (Vec<(String, String)>, Vec<String>) {
    let mut values = Vec::new();
    let mut names = Vec::new();
    for e in at(c, file, "env").as_vec().unwrap() {
        let name = str_at(e, file, "name").to_string();
        if let Some(v) = e["value"].as_str() {
            values.push((name.clone(), v.to_string()));
        }
        names.push(name);
    }
    (values, names)
}

fn env_value<'a>(values: &'a [(String, String)], name: &str) -> &'a str {
    values
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("{SHARDS_YAML}: no env {name} with a value"))
}

/// The claim the Job mounts at its working directory.
fn claim_at_workdir<'a>(job: &'a Yaml, file: &str) -> (&'a str, &'a str) {
    let c = container(job, file);
    let workdir = str_at(c, file, "workingDir");
    let mount = at(c, file, "volumeMounts.0");
    assert_eq!(
        str_at(mount, file, "mountPath"),
        workdir,
        "{file}: the volume must be mounted at the working directory (the inventory, codes/ \
         and parts/ are relative to it)"
    );
    let volume = str_at(mount, file, "name");
    let volumes = at(job, file, "spec.template.spec.volumes")
        .as_vec()
        .unwrap();
    let v = volumes
        .iter()
        .find(|v| v["name"].as_str() == Some(volume))
        .unwrap_or_else(|| panic!("{file}: no volume {volume}"));
    (workdir, str_at(v, file, "persistentVolumeClaim.claimName"))
}

/// The word after `flag` in a shell command line.
fn after<'a>(script: &'a str, flag: &str) -> &'a str {
    let mut words = script.split_whitespace();
    words.find(|w| *w == flag);
    words
        .next()
        .unwrap_or_else(|| panic!("no {flag} in {script}"))
}

#[test]
fn kubernetes_manifests_are_consistent_with_each_other_and_the_binary() {
    let (f, m, p) = (SHARDS_YAML, MERGE_YAML, PVC_YAML);
    let shards = load(f);
    let merge = load(m);
    let pvc = load(p);

    // The shards: an Indexed Job of N pods.
    assert_eq!(str_at(&shards, f, "apiVersion"), "batch/v1");
    assert_eq!(str_at(&shards, f, "kind"), "Job");
    assert_eq!(str_at(&shards, f, "spec.completionMode"), "Indexed");
    let n = int_at(&shards, f, "spec.completions");
    assert!(n >= 1, "{f}: completions {n}");
    let parallelism = int_at(&shards, f, "spec.parallelism");
    assert!(
        (1..=n).contains(&parallelism),
        "{f}: parallelism {parallelism} outside 1..={n}"
    );
    assert_eq!(
        str_at(&shards, f, "spec.template.spec.restartPolicy"),
        "Never"
    );
    assert!(int_at(&shards, f, "spec.backoffLimitPerIndex") >= 0);

    let c = container(&shards, f);
    let name = str_at(c, f, "name");
    let (values, names) = env(c, f);
    assert_eq!(
        env_value(&values, "SHARDS"),
        n.to_string(),
        "{f}: SHARDS must equal completions"
    );
    // Kubernetes sets the index; spancheck reads that variable (and Slurm's first).
    assert_eq!(spancheck::shard::KUBERNETES_ENV, "JOB_COMPLETION_INDEX");
    for var in [
        spancheck::shard::KUBERNETES_ENV,
        spancheck::shard::SLURM_ENV,
    ] {
        assert!(
            !names.iter().any(|n| n == var),
            "{f}: env sets {var}: every pod would run the same shard"
        );
    }
    let cpus = c["env"]
        .as_vec()
        .unwrap()
        .iter()
        .find(|e| e["name"].as_str() == Some("CPUS"))
        .unwrap_or_else(|| panic!("{f}: no env CPUS"));
    assert_eq!(
        str_at(cpus, f, "valueFrom.resourceFieldRef.resource"),
        "requests.cpu"
    );
    assert_eq!(
        str_at(cpus, f, "valueFrom.resourceFieldRef.containerName"),
        name
    );
    at(c, f, "resources.requests.cpu");
    assert_eq!(
        strings(at(c, f, "command"), f, "command"),
        ["/bin/sh", "-c"]
    );
    let script = str_at(c, f, "args.0");
    assert!(
        script.contains("spancheck assess \"$INVENTORY\"")
            && script.contains("--shard \"auto/$SHARDS\"")
            && script.contains("--jobs \"$CPUS\""),
        "{f}: the pod must run `spancheck assess $INVENTORY --shard auto/$SHARDS`: {script}"
    );

    // Bad input (exit 2) fails the index at once; the rule names this container.
    let rules = at(&shards, f, "spec.podFailurePolicy.rules")
        .as_vec()
        .unwrap();
    assert!(
        rules
            .iter()
            .any(|r| r["action"].as_str() == Some("FailIndex")
                && r["onExitCodes"]["containerName"].as_str() == Some(name)
                && r["onExitCodes"]["operator"].as_str() == Some("In")
                && strings(&r["onExitCodes"]["values"], f, "values").contains(&"2".to_string())),
        "{f}: no FailIndex rule on exit code 2 of container {name}"
    );

    // The merge: a plain Job, the same image and volume, reading what the shards write.
    assert_eq!(str_at(&merge, m, "apiVersion"), "batch/v1");
    assert_eq!(str_at(&merge, m, "kind"), "Job");
    assert!(
        merge["spec"]["completionMode"].is_badvalue(),
        "{m}: one merge"
    );
    assert_eq!(
        str_at(&merge, m, "spec.template.spec.restartPolicy"),
        "Never"
    );
    let mc = container(&merge, m);
    assert_eq!(str_at(mc, m, "image"), str_at(c, f, "image"));
    let (shard_dir, shard_claim) = claim_at_workdir(&shards, f);
    let (merge_dir, merge_claim) = claim_at_workdir(&merge, m);
    assert_eq!((merge_dir, merge_claim), (shard_dir, shard_claim));
    let command = strings(at(mc, m, "command"), m, "command");
    assert_eq!(command[..2], ["spancheck", "merge"]);
    assert_eq!(
        command[2],
        after(script, "--out"),
        "{m}: merge must read the directory the shards write"
    );

    // The claim both mount: shared between nodes.
    assert_eq!(str_at(&pvc, p, "kind"), "PersistentVolumeClaim");
    assert_eq!(str_at(&pvc, p, "metadata.name"), shard_claim);
    assert!(
        strings(at(&pvc, p, "spec.accessModes"), p, "accessModes")
            .contains(&"ReadWriteMany".to_string()),
        "{p}: shards on several nodes write to it at once: ReadWriteMany"
    );
}

/// A directory laid out like the volume: the small fixture at the Job's INVENTORY and the
/// shipped rule tables in codes/.
fn volume(inventory: &str) -> PathBuf {
    let dir = tempfile::Builder::new()
        .prefix("k8s-volume")
        .tempdir()
        .unwrap()
        .keep();
    let inv = dir.join(inventory);
    std::fs::create_dir_all(inv.parent().unwrap()).unwrap();
    std::fs::copy(repo("tests/fixtures/inventories/small.toml"), &inv).unwrap();
    std::fs::create_dir_all(dir.join("codes")).unwrap();
    for e in std::fs::read_dir(repo("codes")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("codes").join(e.file_name())).unwrap();
    }
    dir
}

/// Every file under `dir`, recursively, as paths relative to `dir` (sorted), so that the
/// per-bridge pages in `bridges/` are compared byte for byte too.
fn files(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, rel: &Path, v: &mut Vec<String>) {
        for e in std::fs::read_dir(root.join(rel)).unwrap() {
            let e = e.unwrap();
            let rel = rel.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                walk(root, &rel, v);
            } else {
                v.push(rel.to_str().unwrap().to_string());
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, Path::new(""), &mut v);
    v.sort();
    v
}

#[test]
fn kubernetes_pod_commands_shard_and_merge_to_the_unsharded_bytes() {
    let (f, m) = (SHARDS_YAML, MERGE_YAML);
    let shards = load(f);
    let merge = load(m);
    let c = container(&shards, f);
    let script = str_at(c, f, "args.0");
    let (values, _) = env(c, f);
    let dir = volume(env_value(&values, "INVENTORY"));
    let bin = Path::new(env!("CARGO_BIN_EXE_spancheck"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let epoch = env_value(&values, "SOURCE_DATE_EPOCH").to_string();
    // 2 shards of the 2-bridge fixture on track R2 at 60 m/s (under a second each): S-19.4
    // fails there and S-31.9 passes, so one pod's assess exits 1, which the pod turns into 0.
    let options = "--tracks R2 --speeds 60:60:10";
    let n = 2;

    let pod = |index: usize, overrides: &[(&str, &str)]| -> (i32, String) {
        let mut cmd = Command::new("/bin/sh");
        cmd.arg("-c").arg(script).current_dir(&dir);
        for (k, v) in &values {
            cmd.env(k, v);
        }
        cmd.env("SHARDS", n.to_string())
            .env("ASSESS_OPTIONS", options)
            .env("CPUS", "1") // requests.cpu, rounded up to whole cores
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env("PATH", &path);
        for (k, v) in overrides {
            cmd.env(k, v);
        }
        let out = cmd.output().unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let mut logs = String::new();
    for index in 0..n {
        let (code, err) = pod(index, &[]);
        assert_eq!(code, 0, "pod {index}: {err}");
        logs.push_str(&err);
    }
    assert!(
        (logs.contains("shard 1/2: assess exit 0") && logs.contains("shard 2/2: assess exit 1"))
            || (logs.contains("shard 1/2: assess exit 1")
                && logs.contains("shard 2/2: assess exit 0")),
        "one shard holds the failing bridge, and its pod still succeeds: {logs}"
    );
    assert_eq!(
        files(&dir.join("parts")),
        [
            "S-19.4.csv",
            "S-31.9.csv",
            "results.shard-1-of-2.json",
            "results.shard-2-of-2.json"
        ]
    );

    // The merge Job's command, in the same directory.
    let command = strings(at(container(&merge, m), m, "command"), m, "command");
    let merged = Command::new(bin)
        .args(&command[1..])
        .env_remove("SOURCE_DATE_EPOCH") // the merge Job sets none: the date is the shards'
        .current_dir(&dir)
        .output()
        .unwrap();
    let merge_code = merged.status.code().unwrap();

    // The unsharded run of the same inventory and options, from the same directory.
    let mut args = vec![
        "assess",
        env_value(&values, "INVENTORY"),
        "--codes",
        "codes",
        "--out",
        "single",
        "--quiet",
        "--format",
        "json,html",
    ];
    args.extend(options.split_whitespace());
    let single = Command::new(bin)
        .args(&args)
        .env("SOURCE_DATE_EPOCH", &epoch)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        merge_code,
        single.status.code().unwrap(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(merge_code, 1);
    let results = dir.join(after(&command.join(" "), "--out"));
    assert_eq!(files(&results), files(&dir.join("single")));
    assert!(files(&results).contains(&"report.html".to_string()));
    for name in files(&results) {
        assert!(
            std::fs::read(results.join(&name)).unwrap()
                == std::fs::read(dir.join("single").join(&name)).unwrap(),
            "{name}: the merged pods' output differs from the unsharded run's"
        );
    }

    // Bad input: the pod exits 2, which the podFailurePolicy turns into a failed index.
    let (code, err) = pod(0, &[("INVENTORY", "bridges/absent.toml")]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bridges/absent.toml"), "{err}");
}
