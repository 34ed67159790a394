//! One test per shipped rule table; each runs its fixture in `tests/fixtures/codes/cases/`.

use super::fixture::run;

#[test]
fn rdso_bridge_rules_2008() {
    run("rdso-bridge-rules-2008");
}

#[test]
fn aashto_standard_17() {
    run("aashto-standard-17");
}

#[test]
fn arema_ch15() {
    run("arema-ch15");
}

#[test]
fn iran_pub139() {
    run("iran-pub139");
}

#[test]
fn en1991_2_2003() {
    run("en1991-2-2003");
}

#[test]
fn en1990_a2_2005() {
    run("en1990-a2-2005");
}

#[test]
fn iso2631_1_1997() {
    run("iso2631-1-1997");
}

#[test]
fn gb10070_88() {
    run("gb10070-88");
}

#[test]
fn fta_va_90_1003_06() {
    run("fta-va-90-1003-06");
}

#[test]
fn sperling() {
    run("sperling");
}

#[test]
fn tb10621_2014() {
    run("tb10621-2014");
}

#[test]
fn gbt5599_2019() {
    run("gbt5599-2019");
}

#[test]
fn fra_49cfr238_appc() {
    run("fra-49cfr238-appc");
}

/// Every shipped table has a fixture, and every fixture a table.
#[test]
fn every_table_has_a_fixture() {
    let stems = |dir: &str| {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "toml")
                    .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(stems("codes"), stems("tests/fixtures/codes/cases"));
}
