//! A local OpenAI-compatible server that plays a generation model for `cerebra gen --llm-url`,
//! answering the cascade's five stages from the embedded generator's plans, with scripted flaws
//! for some candidates ([`cerebra_taskgen::scripted_model`]). It speaks real HTTP/1.1 chat
//! completions and prints its base URL, then serves until killed.
//!
//! ```text
//! cargo run --release -p cerebra-taskgen --example gen_model &
//! # prints: http://127.0.0.1:PORT/v1
//! cerebra gen --llm-url http://127.0.0.1:PORT/v1 --model scripted --count 12 --out /tmp/llm-gen
//! ```

use cerebra_planners::mock_server::{MockServer, Reply};
use cerebra_taskgen::scripted_model::{answer, prompt_of};

fn main() {
    let started = MockServer::start(|r| {
        let prompt = prompt_of(&r.json());
        let stage = prompt.lines().next().unwrap_or("").to_string();
        eprintln!("request {}: {stage}", r.index);
        let content = answer(&prompt);
        Reply::chat(
            &content,
            (prompt.len() / 4) as u64,
            (content.len() / 4) as u64,
        )
    });
    let server = match started {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot listen on 127.0.0.1: {e}");
            std::process::exit(1);
        }
    };
    println!("{}", server.url());
    loop {
        std::thread::sleep(std::time::Duration::from_secs(3600));
    }
}
