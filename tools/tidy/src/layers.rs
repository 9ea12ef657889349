//! The layering of ARCHITECTURE.md as data: its fenced `layers` block, one rule a line, and
//! the check of the workspace's dependencies against it.
//!
//! - `uses A: B, C` — A's dependencies among the workspace's packages are B and C and what
//!   they use in turn (dependencies point inwards); `uses A: *` lets A use every package.
//!   Every workspace package has a `uses` line, so a new crate must be placed on the map.
//! - `never A, B: X, Y` — A and B must not depend on X or Y (workspace packages or not).
//! - `only A, B: X, Y` — nothing but A and B may depend on X or Y; `only nobody: X`: nothing.
//!
//! Normal and build dependencies are checked (what the crate itself is built with, optional
//! and platform-specific ones included); dev-dependencies are not, as tests and examples may
//! reach further than the crate (a test comparing against `tobj`, say).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// A `layers` block that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LayersError {
    /// The text has no fenced block opened by ```` ```layers ````.
    #[error("no ```layers block")]
    NoBlock,
    /// A line that is not one of the three rules.
    #[error("layers line {line}: `{text}` is not `uses|never|only NAMES: NAMES`")]
    BadLine {
        /// 1-based line in the block.
        line: usize,
        /// The line.
        text: String,
    },
}

/// The rules of one `layers` block.
#[derive(Debug, Default)]
pub struct Rules {
    uses: BTreeMap<String, BTreeSet<String>>,
    never: BTreeMap<String, BTreeSet<String>>,
    only: BTreeMap<String, BTreeSet<String>>,
}

/// How a dependency is used, as `cargo metadata` says (`kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `[dependencies]`.
    Normal,
    /// `[build-dependencies]`.
    Build,
    /// `[dev-dependencies]`.
    Dev,
}

/// One declared dependency of a workspace package.
#[derive(Debug, Clone)]
pub struct Dep {
    /// The package that declares it.
    pub from: String,
    /// The package it names (its package name, not a rename).
    pub to: String,
    /// The table it is declared in.
    pub kind: Kind,
}

/// The workspace's packages and their declared dependencies, from
/// `cargo metadata --format-version 1 --no-deps`.
pub fn from_metadata(metadata: &serde_json::Value) -> (BTreeSet<String>, Vec<Dep>) {
    let mut packages = BTreeSet::new();
    let mut deps = Vec::new();
    for package in metadata["packages"].as_array().into_iter().flatten() {
        let from = package["name"].as_str().unwrap_or_default().to_string();
        for dep in package["dependencies"].as_array().into_iter().flatten() {
            let kind = match dep["kind"].as_str() {
                Some("dev") => Kind::Dev,
                Some("build") => Kind::Build,
                _ => Kind::Normal,
            };
            let to = dep["name"].as_str().unwrap_or_default().to_string();
            deps.push(Dep {
                from: from.clone(),
                to,
                kind,
            });
        }
        packages.insert(from);
    }
    (packages, deps)
}

/// Names separated by commas (empty for an empty list).
fn names(list: &str) -> BTreeSet<String> {
    list.split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .map(String::from)
        .collect()
}

impl Rules {
    /// The rules of the first ```` ```layers ```` block in `markdown`.
    pub fn from_markdown(markdown: &str) -> Result<Rules, LayersError> {
        let mut lines = markdown.lines().skip_while(|l| l.trim() != "```layers");
        lines.next().ok_or(LayersError::NoBlock)?;
        let mut rules = Rules::default();
        for (k, line) in lines.take_while(|l| l.trim() != "```").enumerate() {
            let text = line.split('#').next().unwrap_or_default().trim();
            if text.is_empty() {
                continue;
            }
            let bad = || LayersError::BadLine {
                line: k + 1,
                text: line.to_string(),
            };
            let (rule, rest) = text.split_once(' ').ok_or_else(bad)?;
            let (subjects, objects) = rest.split_once(':').ok_or_else(bad)?;
            let table = match rule {
                "uses" => &mut rules.uses,
                "never" => &mut rules.never,
                "only" => &mut rules.only,
                _ => return Err(bad()),
            };
            let objects = names(objects);
            if rule == "only" {
                // `only A: X` is keyed by the dependency X: who may have it.
                let who: BTreeSet<String> = names(subjects)
                    .into_iter()
                    .filter(|n| n != "nobody")
                    .collect();
                for x in objects {
                    table.entry(x).or_default().extend(who.iter().cloned());
                }
            } else {
                for s in names(subjects) {
                    table.entry(s).or_default().extend(objects.iter().cloned());
                }
            }
        }
        Ok(rules)
    }

    /// Every workspace package `package` may depend on: what it uses, and what those use.
    fn reach(&self, package: &str) -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut todo: Vec<&str> = vec![package];
        while let Some(p) = todo.pop() {
            for q in self.uses.get(p).into_iter().flatten() {
                if seen.insert(q.clone()) {
                    todo.push(q);
                }
            }
        }
        seen
    }

    /// Every rule `deps` of the workspace `packages` break, and every name on the map that is
    /// not a workspace package where one is meant; `known` is every crate name the lock file
    /// has (so that a misspelt `never`/`only` name is caught instead of matching nothing).
    pub fn check(
        &self,
        packages: &BTreeSet<String>,
        deps: &[Dep],
        known: &BTreeSet<String>,
    ) -> Vec<Violation> {
        let mut out = Vec::new();
        let mut map = |text: String| out.push(Violation::Map(text));
        for p in packages.iter().filter(|p| !self.uses.contains_key(*p)) {
            map(format!("{p} has no `uses` line"));
        }
        for (p, used) in &self.uses {
            for name in std::iter::once(p).chain(used.iter().filter(|u| *u != "*")) {
                if !packages.contains(name) {
                    map(format!("`uses {p}` names {name}, not a workspace package"));
                }
            }
        }
        let mentioned = self.never.iter().chain(self.only.iter());
        for (key, set) in mentioned {
            for name in std::iter::once(key).chain(set) {
                if !packages.contains(name) && !known.contains(name) {
                    map(format!(
                        "the layers name {name}, which is no crate of the lock file"
                    ));
                }
            }
        }
        for dep in deps.iter().filter(|d| d.kind != Kind::Dev) {
            out.extend(self.check_one(packages, dep));
        }
        out
    }

    /// The rules one dependency breaks.
    fn check_one(&self, packages: &BTreeSet<String>, dep: &Dep) -> Vec<Violation> {
        let mut out = Vec::new();
        let broken = |rule: &str| Violation::Dep {
            from: dep.from.clone(),
            to: dep.to.clone(),
            rule: rule.to_string(),
        };
        let any = self.uses.get(&dep.from).is_some_and(|u| u.contains("*"));
        if packages.contains(&dep.to) && !any && !self.reach(&dep.from).contains(&dep.to) {
            out.push(broken(&format!("`uses {}` does not reach it", dep.from)));
        }
        if self
            .never
            .get(&dep.from)
            .is_some_and(|n| n.contains(&dep.to))
        {
            out.push(broken(&format!("`never {}: {}`", dep.from, dep.to)));
        }
        if let Some(who) = self.only.get(&dep.to) {
            if !who.contains(&dep.from) {
                let who = if who.is_empty() {
                    "nobody".to_string()
                } else {
                    who.iter().cloned().collect::<Vec<_>>().join(", ")
                };
                out.push(broken(&format!("`only {who}: {}`", dep.to)));
            }
        }
        out
    }
}

/// A rule broken.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum Violation {
    /// A dependency the layers forbid.
    Dep {
        /// The package that declares it.
        from: String,
        /// The package it names.
        to: String,
        /// The rule, as written in the block.
        rule: String,
    },
    /// The map itself is wrong: a package without a place, a name that is no crate.
    Map(String),
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Violation::Dep { from, to, rule } => write!(f, "{from} depends on {to}: {rule}"),
            Violation::Map(text) => write!(f, "ARCHITECTURE.md's layers: {text}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str =
        "text\n```layers\n# comment\nuses app: *\nuses web: core\nuses core: kernel\n\
        uses kernel:\nnever web: kernel, ecs\nonly app: clap\nonly nobody: app\n```\nafter\n";

    fn dep(from: &str, to: &str, kind: Kind) -> Dep {
        Dep {
            from: from.into(),
            to: to.into(),
            kind,
        }
    }

    fn check(deps: &[Dep]) -> Vec<String> {
        let rules = Rules::from_markdown(MAP).unwrap();
        let packages = ["app", "web", "core", "kernel"].map(String::from).into();
        let known = ["ecs", "clap"].map(String::from).into();
        rules
            .check(&packages, deps, &known)
            .iter()
            .map(|v| v.to_string())
            .collect()
    }

    #[test]
    fn inward_dependencies_pass_and_dev_dependencies_are_free() {
        let ok = [
            dep("app", "web", Kind::Normal),
            dep("app", "kernel", Kind::Normal),
            dep("app", "clap", Kind::Normal),
            dep("core", "kernel", Kind::Build),
            dep("web", "core", Kind::Normal),
            dep("kernel", "web", Kind::Dev),
            dep("kernel", "clap", Kind::Dev),
        ];
        assert_eq!(check(&ok), Vec::<String>::new());
    }

    #[test]
    fn each_rule_names_what_it_forbids() {
        let bad = [
            dep("kernel", "core", Kind::Normal),
            dep("web", "kernel", Kind::Normal),
            dep("web", "ecs", Kind::Build),
            dep("core", "clap", Kind::Normal),
            dep("core", "app", Kind::Normal),
        ];
        assert_eq!(
            check(&bad),
            [
                "kernel depends on core: `uses kernel` does not reach it",
                // Reachable through core, and still forbidden by its own rule.
                "web depends on kernel: `never web: kernel`",
                "web depends on ecs: `never web: ecs`",
                "core depends on clap: `only app: clap`",
                "core depends on app: `uses core` does not reach it",
                "core depends on app: `only nobody: app`",
            ]
        );
    }

    #[test]
    fn the_map_must_place_every_package_and_name_real_crates() {
        let rules = Rules::from_markdown("```layers\nuses a: b\nnever a: tokyo\n```").unwrap();
        let packages = ["a", "c"].map(String::from).into();
        let got: Vec<String> = rules
            .check(&packages, &[], &BTreeSet::new())
            .iter()
            .map(|v| v.to_string())
            .collect();
        assert_eq!(
            got,
            [
                "ARCHITECTURE.md's layers: c has no `uses` line",
                "ARCHITECTURE.md's layers: `uses a` names b, not a workspace package",
                "ARCHITECTURE.md's layers: the layers name tokyo, which is no crate of the lock file",
            ]
        );
    }

    #[test]
    fn a_malformed_block_is_refused() {
        assert!(matches!(
            Rules::from_markdown("no block"),
            Err(LayersError::NoBlock)
        ));
        let e = Rules::from_markdown("```layers\nuses a: b\nmay a b\n```").unwrap_err();
        assert_eq!(
            e.to_string(),
            "layers line 2: `may a b` is not `uses|never|only NAMES: NAMES`"
        );
    }

    #[test]
    fn metadata_gives_packages_and_kinds() {
        let json = serde_json::json!({ "packages": [
            { "name": "a", "dependencies": [
                { "name": "b", "kind": null }, { "name": "c", "kind": "dev" }, { "name": "d", "kind": "build" } ] },
            { "name": "b", "dependencies": [] } ] });
        let (packages, deps) = from_metadata(&json);
        assert_eq!(packages, ["a", "b"].map(String::from).into());
        let kinds: Vec<_> = deps.iter().map(|d| (d.to.as_str(), d.kind)).collect();
        assert_eq!(
            kinds,
            [("b", Kind::Normal), ("c", Kind::Dev), ("d", Kind::Build)]
        );
    }
}
