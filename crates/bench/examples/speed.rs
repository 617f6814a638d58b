//! Symbolic-backend throughput on the starter suite, without the CLI: `cargo run --release -p
//! cerebra-bench --example speed [seconds]`.

fn main() {
    let secs: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2.0);
    let tasks = match cerebra_bench::starter::starter_tasks() {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let r = cerebra_bench::speed::bench_symbolic(&tasks, secs);
    println!(
        "{} tasks: {:.0} skill steps/s, {:.0} episodes/s (1 thread), {:.0} episodes/s ({} threads)",
        tasks.len(),
        r.skill_steps_per_s,
        r.episodes_per_s,
        r.episodes_per_s_parallel,
        r.threads
    );
}
