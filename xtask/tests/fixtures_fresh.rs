//! Plain `cargo test` catches stale fixtures.

#[test]
fn committed_fixtures_match_the_generator() {
    let root = xtask::workspace_root();
    xtask::fixtures::check(&root.join("fixtures")).expect("fixtures up to date");
}
