//! The `containment` binary: CLI subcommands natively; without one, the interactive app.
//! On wasm32 the same binary is the web app's entry point.

#[cfg(not(target_arch = "wasm32"))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    use clap::Parser as _;
    use containment::cli;
    let args = cli::Cli::parse();
    match args.command {
        Some(cmd) => match cli::main_with(cmd) {
            Ok(()) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {:#}", e.error);
                std::process::ExitCode::from(u8::try_from(e.code).unwrap_or(1))
            }
        },
        None => run_app(args.open),
    }
}

#[cfg(all(not(target_arch = "wasm32"), feature = "app"))]
fn run_app(open: Option<String>) -> std::process::ExitCode {
    match containment::app::run_native(open) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the app could not start: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(all(not(target_arch = "wasm32"), not(feature = "app")))]
fn run_app(_open: Option<String>) -> std::process::ExitCode {
    eprintln!(
        "this build has no app (built without the \"app\" feature); try `containment run paper --out out`, or see --help"
    );
    std::process::ExitCode::from(2)
}

#[cfg(target_arch = "wasm32")]
fn main() {
    #[cfg(feature = "app")]
    containment::app::start_web();
}
