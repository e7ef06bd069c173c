//! The table of [`crate::settings`] against what the command line and the file accept: each
//! flag declared once (the same help under `compile` and `simulate`), each whole-number
//! setting bounded alike by its flag and its key, and the refinement budget resolved by its
//! own name before the old spelling.

use super::{Cli, Command};
use crate::settings::{self, Block, Whole, TABLE};
use clap::{CommandFactory, Parser};

/// `pwac compile x.pwa` with `args`: is it accepted?
fn flag_accepts(args: &[&str]) -> bool {
    let mut argv = vec!["pwac", "compile", "x.pwa"];
    argv.extend_from_slice(args);
    Cli::try_parse_from(argv).is_ok()
}

/// A one-system file with `setting` in its block: does the front end accept it?
fn key_accepts(block: Block, setting: &str) -> bool {
    let block = match block {
        Block::Abstraction => "abstraction",
        Block::Controller => "controller",
    };
    let src = format!(
        "system s {{ state x in [0, 4]; input u in [-1, 1]; region g = {{ x <= 1 }};
           mode m on {{ x <= 4 }} {{ x' = 0.5 x + u; }} }}
         {block} for s {{ {setting} }}
         spec r for s = F g;"
    );
    crate::lower::compile_str("t.pwa", &src).is_ok()
}

/// Every flag of the table is an argument of both `compile` and `simulate`, with the table's
/// help, and the two commands' help of it is the same.
#[test]
fn every_flag_is_declared_once_for_both_commands() {
    let cli = Cli::command();
    let sub = |name: &str| {
        cli.find_subcommand(name)
            .unwrap_or_else(|| panic!("no `{name}`"))
            .clone()
    };
    let (compile, simulate) = (sub("compile"), sub("simulate"));
    for m in TABLE {
        let Some(flag) = m.flag else { continue };
        let help = |c: &clap::Command| {
            c.get_arguments()
                .find(|a| a.get_long() == Some(flag))
                .and_then(|a| a.get_help())
                .map(|h| h.to_string())
        };
        assert_eq!(
            help(&compile).as_deref(),
            Some(m.doc),
            "--{flag} of compile"
        );
        assert_eq!(
            help(&simulate).as_deref(),
            Some(m.doc),
            "--{flag} of simulate"
        );
    }
}

/// The key and the flag of a whole-number setting accept the same range: its bounds, and
/// not one past them.
#[test]
fn whole_settings_accept_the_same_range_as_flag_and_key() {
    let wholes: [&Whole; 5] = [
        &settings::ORDER,
        &settings::MAX_STATES,
        &settings::MAX_TRANSITIONS,
        &settings::REFINE_MAX_STATES,
        &settings::INPUTS_GRID,
    ];
    for w in wholes {
        let (Some(key), Some(flag)) = (w.meta.key, w.meta.flag) else {
            panic!("{:?} has a key and a flag", w.meta)
        };
        // `inputs grid K;` is the one key with a word before its number.
        let key = if key == "inputs" { "inputs grid" } else { key };
        let mut values = vec![(w.min, true), (w.max, true), (w.max + 1, false)];
        if w.min > 0 {
            values.push((w.min - 1, false));
        }
        for (v, ok) in values {
            let v = v.to_string();
            let long = format!("--{flag}");
            assert_eq!(flag_accepts(&[&long, &v]), ok, "{long} {v}");
            // One input: a grid of 1000 per axis is 1000 classes, within the class bound.
            let setting = format!("{key} {v};");
            let by_key = key_accepts(w.meta.block, &setting);
            assert_eq!(by_key, ok, "`{setting}`");
        }
    }
}

/// The keys sema knows are the table's, block by block.
#[test]
fn sema_knows_every_key_of_the_table() {
    for m in TABLE {
        let Some(key) = m.key else { continue };
        let setting = match key {
            "order" => "order 1;".to_string(),
            "precision" => "precision 0.5;".to_string(),
            "split" => "split bisect;".to_string(),
            "refine" => "refine;".to_string(),
            "refine_with" => "refine_with bisim;".to_string(),
            "semantics" => "semantics game;".to_string(),
            "inputs" => "inputs grid 2;".to_string(),
            k => format!("{k} 5;"),
        };
        assert!(key_accepts(m.block, &setting), "`{setting}`");
    }
    assert!(!key_accepts(Block::Abstraction, "max_cells 5;"));
}

/// The refinement budget: `--refine-max-states`, then `--max-states`, then the file's
/// `refine_max_states`, then its `max_states`, then the default.
#[test]
fn the_refinement_budget_has_its_own_name() {
    let budget = |file: &str, args: &[&str]| {
        let src = format!(
            "system s {{ state x in [0, 4]; input u in [-1, 1]; region g = {{ x <= 1 }};
               mode m on {{ x <= 4 }} {{ x' = 0.5 x + u; }} }}
             abstraction for s {{ refine; {file} }}
             spec r for s = F g;"
        );
        let p = crate::lower::compile_str("t.pwa", &src).expect("the file compiles");
        let mut argv = vec!["pwac", "compile", "x.pwa"];
        argv.extend_from_slice(args);
        let Command::Compile(a) = Cli::try_parse_from(argv).expect("flags parse").command else {
            panic!("compile")
        };
        crate::pipeline::state_budget(&a.overrides(), &p.systems[0])
    };
    assert_eq!(budget("", &[]), settings::DEFAULT_REFINE_MAX_STATES);
    assert_eq!(budget("max_states 50;", &[]), 50);
    assert_eq!(budget("max_states 50; refine_max_states 7;", &[]), 7);
    assert_eq!(budget("refine_max_states 7;", &["--max-states", "9"]), 9);
    assert_eq!(
        budget(
            "refine_max_states 7;",
            &["--max-states", "9", "--refine-max-states", "5"]
        ),
        5
    );
    // The uniform A_M's bound is not the budget's.
    let src = "system s { state x in [0, 4]; input u in [-1, 1]; region g = { x <= 1 };
                 mode m on { x <= 4 } { x' = 0.5 x + u; } }
               abstraction for s { refine_max_states 7; }
               spec r for s = F g;";
    let p = crate::lower::compile_str("t.pwa", src).expect("the file compiles");
    let plan = crate::pipeline::plan(&Default::default(), &p.systems[0]);
    assert_eq!(plan.max_states, settings::DEFAULT_MAX_STATES);
}
