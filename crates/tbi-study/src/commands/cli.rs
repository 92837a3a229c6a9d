//! The `tbi` command line: parses the arguments (clap derive) and dispatches to
//! [`crate::commands`]. Results go to files, progress and diagnostics to stderr. Exit codes:
//! 0 ok, 1 some jobs or checks failed, 2 bad input or I/O, 130 interrupted.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands;
use crate::io::input::InputError;

/// tbi — train–bridge dynamic interaction studies.
#[derive(Debug, Parser)]
#[command(
    name = "tbi",
    version,
    about = "tbi: how a railway bridge and the trains crossing it respond to each other (DAF, deck and car-body accelerations, riding comfort), one case or parallel resumable parameter studies",
    long_about = None,
    after_help = "Exit codes: 0 ok, 1 some jobs or checks failed, 2 bad input or I/O, 130 interrupted (a re-run resumes).\nDocumentation: README.md and docs/ in the source repository."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one case (one train, one speed, one bridge, one track).
    Simulate {
        /// Case file (JSON; every field optional, defaults = the paper's case). `-` reads stdin.
        case: Option<PathBuf>,
        /// Output folder for summary.json and history.csv; `-` prints summary.json to stdout.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the case's speed, in m/s.
        #[arg(long, value_name = "M_PER_S")]
        speed: Option<f64>,
    },
    /// Print a study's axes, grid points, jobs, time steps and an estimate of the wall time.
    Plan {
        /// Study file (JSON).
        study: PathBuf,
        /// Threads the estimate assumes (default: as `tbi run` would use).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Skip the short calibration run (no wall-time estimate).
        #[arg(long)]
        no_calibrate: bool,
    },
    /// Run a study's jobs in parallel into DIR (resumes if DIR holds a partial run).
    Run {
        /// Study file (JSON).
        study: PathBuf,
        /// Results folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Worker threads (0 or absent: SLURM_CPUS_PER_TASK, else all logical CPUs; more than the
        /// logical CPUs are capped to them, with a note).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Run only shard I of N (0-based, e.g. "$SLURM_ARRAY_TASK_ID/8") into DIR/shards/I.jsonl.
        #[arg(long, value_name = "I/N")]
        shard: Option<crate::study::ShardSpec>,
        /// Integrate up to K jobs that differ only in their random roughness together (1: every
        /// job alone). Results are the same bits whatever K ≥ 1. 0: every job through the
        /// unbatched solver (for comparison: rough jobs then equal within 1e-12, not bit for bit).
        #[arg(long, value_name = "K", default_value_t = crate::run::runner::DEFAULT_BATCH as u64,
              value_parser = clap::value_parser!(u64).range(0..=1024))]
        batch: u64,
    },
    /// Check that every shard of DIR is complete, then write jobs.jsonl, summaries and report.
    Merge {
        /// Results folder with shards/.
        dir: PathBuf,
    },
    /// Write (and with --submit, submit) a Slurm array script of N shards and a merge job.
    Slurm {
        /// Study file (JSON).
        study: PathBuf,
        /// Results folder (on a file system the compute nodes share).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Number of array tasks (shards).
        #[arg(long, value_name = "N")]
        shards: usize,
        /// Run at most K tasks at once (`--array=0-(N-1)%K`).
        #[arg(long, value_name = "K")]
        throttle: Option<usize>,
        /// CPUs per task (tbi sizes its thread pool from SLURM_CPUS_PER_TASK).
        #[arg(long, value_name = "C", default_value_t = 1)]
        cpus_per_task: usize,
        /// An extra #SBATCH line for both scripts, e.g. --sbatch "--account=abc" --sbatch "--time=02:00:00".
        #[arg(long = "sbatch", value_name = "LINE", allow_hyphen_values = true)]
        sbatch_lines: Vec<String>,
        /// How the merge job depends on the array.
        #[arg(long, value_name = "afterok|afterany", default_value = "afterok")]
        merge_after: crate::run::cluster::MergeDependency,
        /// Submit both scripts with sbatch --parsable and print the job ids.
        #[arg(long)]
        submit: bool,
    },
    /// Rebuild summary.csv and summary.json of DIR from its job records (also of a partial run)
    Summarize {
        /// Results folder.
        dir: PathBuf,
    },
    /// Run the paper's reference studies (embedded in the binary) into OUT/STUDY/ with reports.
    Paper {
        /// Results folder.
        #[arg(long, value_name = "DIR", default_value = "results/paper")]
        out: PathBuf,
        /// Run every paper study (Figs. 4, 6-16, the mass calibration and the spectrum sensitivity), not only Figs. 6, 9, 10, 12.
        #[arg(long)]
        all: bool,
        /// Discard earlier results in the study folders first (recompute everything).
        #[arg(long)]
        fresh: bool,
        /// Worker threads (0 or absent: SLURM_CPUS_PER_TASK, else all logical CPUs; more than the
        /// logical CPUs are capped to them, with a note).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write DIR/report.html (self-contained) and DIR/report.md from DIR's results.
    Report {
        /// Results folder.
        dir: PathBuf,
        /// Also print report.html to DIR/report.pdf (A4) with headless Chromium (`chromium` on
        /// PATH or the TBI_CHROMIUM variable).
        #[arg(long)]
        pdf: bool,
    },
    /// List the train library (name, model, axles, length, mass, source), or print one train
    Trains {
        /// A train of the library (e.g. HSLM-A4): its axles and loads.
        name: Option<String>,
        /// Print the train as JSON: name, source, axles_m (from the first axle), loads_n, length_m.
        #[arg(long)]
        json: bool,
        /// Check the train of a case file against the HSLM validity limits of EN 1991-2 Annex E
        /// (exit 1 when HSLM does not cover it).
        #[arg(long, value_name = "CASE.json", conflicts_with_all = ["name", "json"])]
        check: Option<PathBuf>,
        /// The train's signature G(λ) for wavelengths 4–30 m (the DER decomposition of ERRI
        /// D214): a table, or with --json the arrays.
        #[arg(long, requires = "name")]
        signature: bool,
        /// Damping ratio of the damped signature column and of the bridge estimate (default:
        /// the bridge's with --bridge, else 0.01).
        #[arg(long, value_name = "ZETA", requires = "signature")]
        damping_ratio: Option<f64>,
        /// Also draw the signature as an SVG plot into FILE.
        #[arg(long, value_name = "FILE.svg", requires = "signature")]
        plot: Option<PathBuf>,
        /// The DER estimate of the largest mid-span acceleration of this case's simply supported
        /// span under the train, and the speed where it occurs (40 m/s to 1.2 × the line speed).
        #[arg(long, value_name = "CASE.json", requires = "signature")]
        bridge: Option<PathBuf>,
        /// Line speed for --bridge [km/h].
        #[arg(
            long,
            value_name = "KM_H",
            default_value_t = 300.0,
            requires = "bridge"
        )]
        line_speed_km_h: f64,
    },
    /// The EN 1991-2 §6.4.6 dynamic analysis of a case's bridge: HSLM-A1…A10 (and --train)
    /// from 40 m/s to 1.2 × the line speed, written and run as a study into DIR, with the
    /// verification sheet DIR/en1991.json and the report.
    En1991 {
        /// Case file (JSON) with the bridge; no vehicle or speed (the analysis sets them).
        case: PathBuf,
        /// Maximum line speed V at the site [km/h]; speeds run to 1.2 V.
        #[arg(long, value_name = "V")]
        line_speed_km_h: f64,
        /// Results folder (required unless --screen).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Only the decision of EN 1991-2 Fig. 6.9, whether a dynamic analysis is required
        /// (no time integration): printed, and written to DIR/screen.json with --out.
        #[arg(long, conflicts_with_all = ["deck", "mass_kg_m", "trains", "train_files", "hslm_b", "speed_step_km_h", "roughness_samples",
            "study_only", "pdf", "alpha", "cover_depth_m", "comfort",
            "end_rotation_limit_rad", "deck_end_overhang_m", "damping_length", "threads"])]
        screen: bool,
        /// With --screen: print the decision as JSON.
        #[arg(long, requires = "screen")]
        json: bool,
        /// Track maintenance: Φ₂ and ½φ'' (careful) or Φ₃ and φ'' (standard).
        #[arg(long, value_enum, default_value = "careful")]
        maintenance: crate::en1991::MaintenanceArg,
        /// Generation of the Eurocodes whose clauses the sheet names.
        #[arg(long, value_enum, default_value = "2003")]
        edition: crate::en1991::Edition,
        /// Classification factor α of LM71 and SW/0 (EN 1991-2 §6.3.2(3)).
        #[arg(long, default_value_t = 1.0)]
        alpha: f64,
        /// Fill from the top of the deck to the top of the sleepers, in m (Φ reduced above
        /// 1.0 m, EN 1991-2 Eq. 6.6).
        #[arg(long, value_name = "M", default_value_t = 0.0)]
        cover_depth_m: f64,
        /// Passenger comfort level of EN 1990 Table A2.9 (b_v 1.0, 1.3, 2.0 m/s²) for the
        /// comfort checks by deflection and by car-body acceleration.
        #[arg(long, value_enum, default_value = "very-good")]
        comfort: crate::en1991::Comfort,
        /// End-rotation limit at the deck ends, in rad, set by the National Annex (without it
        /// the rotation is reported, not judged).
        #[arg(long, value_name = "RAD")]
        end_rotation_limit_rad: Option<f64>,
        /// Distance from the bearing axis to the deck end, in m: the deck-end vertical
        /// displacement θ × overhang (EN 1991-2 §6.5.4.5.2) is checked with it.
        #[arg(long, value_name = "M")]
        deck_end_overhang_m: Option<f64>,
        /// The length EN 1991-2 Table 6.6 (and Δζ) is entered with on a continuous deck:
        /// L_Φ of Table 6.2, or the longest span (a series takes each span's own length).
        #[arg(long, value_enum, default_value = "l-phi")]
        damping_length: crate::en1991::DampingLength,
        /// Bridge type of EN 1991-2 Table 6.6 (the damping); required unless the case gives
        /// bridge.damping_ratio.
        #[arg(long, value_enum)]
        bridge_type: Option<crate::en1991::Kind>,
        /// Track on the deck: the deck-acceleration limit (3.5 or 5 m/s²).
        #[arg(long, value_enum, default_value = "ballasted")]
        deck: crate::en1991::Deck,
        /// Lower- and upper-bound mass per length [kg/m] (EN 1991-2 §6.4.6.3.2), as LOW,HIGH.
        #[arg(long, value_name = "LOW,HIGH", value_parser = parse_pair)]
        mass_kg_m: Option<(f64, f64)>,
        /// Another train of the library to analyse (repeatable).
        #[arg(long = "train", value_name = "NAME")]
        trains: Vec<String>,
        /// Trains given as axle lists, run as moving forces (repeatable): a CSV with the
        /// columns position_m, load_n (one formation, named after the file), a folder of such
        /// files, or one CSV with a formation column (as `tbi screen` reads them).
        #[arg(long = "train-file", value_name = "PATH")]
        train_files: Vec<PathBuf>,
        /// HSLM-B for the simply supported spans below 7 m (EN 1991-2 §6.4.6.1.1(5)): N forces
        /// of 170 kN at spacing d (m), as N,D, read from EN 1991-2 Fig. 6.14 for the span and
        /// the speed (tbi does not choose them).
        #[arg(long, value_name = "N,D", value_parser = parse_hslm_b)]
        hslm_b: Option<(usize, f64)>,
        /// Step of the speed series [km/h], at most 5.
        #[arg(long, value_name = "KM_H", default_value_t = 5.0)]
        speed_step_km_h: f64,
        /// Track realisations of the case's random roughness (`track.random`) for the
        /// simulated rough-track increment next to φ'' (interaction trains; 3 … 1000, default
        /// 10); the analysis itself runs on the smooth track.
        #[arg(long, value_name = "N")]
        roughness_samples: Option<usize>,
        /// Write DIR/en1991_study.json and stop (to run it with `tbi slurm`; then run this
        /// command again for the sheet).
        #[arg(long)]
        study_only: bool,
        /// Also print the sheet's report to DIR/report.pdf (A4) with headless Chromium.
        #[arg(long)]
        pdf: bool,
        /// Worker threads (0 or absent: SLURM_CPUS_PER_TASK, else all logical CPUs; more than the
        /// logical CPUs are capped to them, with a note).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Screen every train of a catalogue on every bridge of a catalogue: the signature
    /// estimate first, exact modal passages where it does not clear the deck limit by the
    /// margin; writes DIR/screen.csv, screen.json, screen_heatmap.svg and report.md (exit 1 when
    /// a pair fails).
    Screen {
        /// Bridge catalogue (CSV: id, span_m, mass_per_length_kg_m, first_frequency_hz,
        /// damping_ratio; one simply supported span per row).
        #[arg(long, value_name = "BRIDGES.csv")]
        bridges: PathBuf,
        /// Train formations: a CSV with columns formation, position_m, load_n, or a folder of
        /// CSV files (position_m, load_n), one formation each.
        #[arg(long, value_name = "FILE|DIR")]
        trains: Option<PathBuf>,
        /// A train of the library to screen too, as its static axle loads (repeatable).
        #[arg(long = "train", value_name = "NAME")]
        library_trains: Vec<String>,
        /// Line speed [km/h]; speeds run from 40 m/s to 1.2 × it.
        #[arg(long, value_name = "V")]
        line_speed_km_h: f64,
        /// Track on the decks: the deck-acceleration limit (3.5 or 5 m/s²).
        #[arg(long, value_enum, default_value = "ballasted")]
        deck: crate::en1991::Deck,
        /// A pair is cleared by its estimate when estimate × margin ≤ limit.
        #[arg(long, default_value_t = commands::DEFAULT_MARGIN)]
        margin: f64,
        /// Run exact passages for every pair (to check what the estimate cleared).
        #[arg(long)]
        all_exact: bool,
        /// Results folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Worker threads (0 or absent: SLURM_CPUS_PER_TASK, else all logical CPUs).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No summary line.
        #[arg(long, short)]
        quiet: bool,
        /// Run only the pairs k with k mod N = I (0-based, e.g. "$SLURM_ARRAY_TASK_ID/8") into
        /// DIR/shards/I.csv; then `--merge` with the same catalogues and options.
        #[arg(long, value_name = "I/N", conflicts_with = "merge")]
        shard: Option<crate::study::ShardSpec>,
        /// Join DIR/shards/ into the outputs of an unsharded screen (refused when a shard is
        /// missing or was run with other inputs).
        #[arg(long)]
        merge: bool,
    },
    /// Write DIR's job records (and summary) as typed columnar files: jobs.parquet and
    /// summary.parquet, or jobs.csv.
    Export {
        /// Results folder.
        dir: PathBuf,
        /// parquet (jobs.parquet, summary.parquet) or csv (jobs.csv).
        #[arg(long, value_enum, default_value = "parquet")]
        format: crate::files::export::Format,
    },
    /// Run the built-in reference problems and print tbi against the references.
    Validate {
        /// Print the table as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// "N,D" as a count and a spacing.
fn parse_hslm_b(s: &str) -> Result<(usize, f64), String> {
    let (n, d) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}`: give N,D (forces, spacing in m)"))?;
    let n = n
        .trim()
        .parse::<usize>()
        .map_err(|e| format!("`{n}`: {e} (N, a whole number of forces)"))?;
    let d = d.trim().parse::<f64>().map_err(|e| format!("`{d}`: {e}"))?;
    Ok((n, d))
}

/// "LOW,HIGH" as two numbers.
fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}`: give LOW,HIGH"))?;
    let num = |x: &str| x.trim().parse::<f64>().map_err(|e| format!("`{x}`: {e}"));
    Ok((num(a)?, num(b)?))
}

/// Run the CLI; the process exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        // stdout closed by the reader (`tbi validate --json | head -1`): not an error
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(input) = e.downcast_ref::<InputError>() {
                eprintln!("error: {input}");
            } else {
                eprintln!("error: {e:#}");
            }
            ExitCode::from(2)
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Simulate { case, out, speed } => commands::simulate(case, out, speed),
        Command::Validate { json } => commands::validate(json),
        Command::Export { dir, format } => commands::export(&dir, format),
        Command::En1991 {
            case,
            line_speed_km_h,
            out,
            screen,
            json,
            maintenance,
            edition,
            alpha,
            cover_depth_m,
            comfort,
            end_rotation_limit_rad,
            deck_end_overhang_m,
            damping_length,
            bridge_type,
            deck,
            mass_kg_m,
            trains,
            train_files,
            hslm_b,
            speed_step_km_h,
            roughness_samples,
            study_only,
            pdf,
            threads,
            quiet,
        } => {
            let text = crate::io::input::read_text(&case)?;
            let value: serde_json::Value = crate::io::input::parse_json(&case, &text)?;
            let o = crate::en1991::Options {
                line_speed_km_h,
                bridge_type,
                deck,
                mass_kg_m,
                trains,
                train_files,
                hslm_b,
                step_km_h: speed_step_km_h,
                roughness_samples,
                study_only,
                alpha,
                maintenance,
                edition,
                cover_depth_m,
                comfort,
                end_rotation_limit_rad,
                deck_end_overhang_m,
                damping_length,
            };
            if screen {
                return crate::en1991::run_screen(&case, &value, &o.screen(), out.as_deref(), json);
            }
            let Some(out) = out else {
                return Err(crate::io::input::InputError(
                    "--out DIR is required (the analysis writes its study, records and sheet there); only --screen prints without it".into(),
                )
                .into());
            };
            let code = crate::en1991::run(&case, &value, &out, &o, threads, quiet)?;
            // the sheet is written whatever its verdict (exit 1 is a failed check)
            if pdf && !study_only && out.join("report.html").exists() {
                let p = out.join("report.pdf");
                crate::report::print_pdf(&out.join("report.html"), &p)?;
                if !quiet {
                    eprintln!("wrote {}", p.display());
                }
            }
            Ok(code)
        }
        Command::Screen {
            bridges,
            trains,
            library_trains,
            line_speed_km_h,
            deck,
            margin,
            all_exact,
            out,
            threads,
            quiet,
            shard,
            merge,
        } => commands::screen_command(&commands::ScreenArgs {
            bridges,
            trains,
            library_trains,
            line_speed_km_h,
            deck,
            margin,
            all_exact,
            out,
            threads,
            quiet,
            shard,
            merge,
        }),
        Command::Trains {
            check: Some(case), ..
        } => commands::trains_check(&case),
        Command::Trains {
            name: Some(name),
            json,
            signature: true,
            damping_ratio,
            plot,
            bridge,
            line_speed_km_h,
            ..
        } => commands::trains_signature(
            &name,
            json,
            damping_ratio,
            plot.as_deref(),
            bridge.as_ref(),
            line_speed_km_h,
        ),
        Command::Trains { name, json, .. } => commands::trains(name.as_deref(), json),
        Command::Plan {
            study,
            threads,
            no_calibrate,
        } => commands::plan(&study, threads, !no_calibrate),
        Command::Run {
            study,
            out,
            threads,
            quiet,
            shard: None,
            batch,
        } => commands::run_study(&study, &out, threads, quiet, batch as usize),
        Command::Run {
            study,
            out,
            threads,
            quiet,
            shard: Some(shard),
            batch,
        } => commands::run_shard(&study, &out, threads, quiet, shard, batch as usize),
        Command::Merge { dir } => commands::merge(&dir),
        Command::Slurm {
            study,
            out,
            shards,
            throttle,
            cpus_per_task,
            sbatch_lines,
            merge_after,
            submit,
        } => commands::slurm(
            &study,
            &out,
            crate::run::cluster::SlurmOptions {
                shards,
                throttle,
                cpus_per_task,
                sbatch_lines,
                merge_dependency: merge_after,
                submit,
            },
        ),
        Command::Summarize { dir } => commands::summarize(&dir),
        Command::Report { dir, pdf } => commands::report(&dir, pdf),
        Command::Paper {
            out,
            all,
            fresh,
            threads,
            quiet,
        } => commands::paper(&out, all, fresh, threads, quiet),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
