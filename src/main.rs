//! `aosd`: serve (default), print the OpenAPI document, or check a running server.

use clap::{Parser, Subcommand};

/// mimalloc keeps freed pages for reuse: with glibc's allocator every profile solve
/// page-faulted its per-mesh buffers back in (132 faults per baseline solve against
/// none), which cost ~10 % of the wave solve.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use aosd::http::config::Config;
use aosd::http::router::openapi_json;
use aosd::http::server::{Server, healthcheck, init_tracing};

#[derive(Parser)]
#[command(
    name = "aosd",
    version,
    about = "Axial oscillation tool dynamics service"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    config: Config,
}

#[derive(Subcommand)]
enum Command {
    /// Serve the API (the default).
    Serve,
    /// Print the OpenAPI 3.1 document.
    Openapi,
    /// Exit 0 when the server at the configured address is healthy.
    Healthcheck,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match cli.command.unwrap_or(Command::Serve) {
        Command::Openapi => {
            print!("{}", openapi_json());
            std::process::ExitCode::SUCCESS
        }
        Command::Healthcheck => {
            if healthcheck(&cli.config) {
                std::process::ExitCode::SUCCESS
            } else {
                std::process::ExitCode::FAILURE
            }
        }
        Command::Serve => {
            init_tracing(cli.config.log_format);
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .worker_threads(cli.config.io_threads())
                .thread_name("aosd-io")
                .enable_all()
                .build();
            let runtime = match runtime {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("aosd: cannot start the runtime: {e}");
                    return std::process::ExitCode::FAILURE;
                }
            };
            let result = runtime.block_on(async {
                let server = Server::bind(cli.config).await?;
                server.run().await
            });
            match result {
                Ok(()) => std::process::ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("aosd: {e}");
                    std::process::ExitCode::FAILURE
                }
            }
        }
    }
}
