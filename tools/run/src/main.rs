fn main() -> std::process::ExitCode {
    eps_run::cli::main()
}
