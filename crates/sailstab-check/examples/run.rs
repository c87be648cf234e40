fn main() {
    let t = std::time::Instant::now();
    let c = sailstab_check::run(&sailstab_check::Settings::default());
    print!("{}", sailstab_check::to_table(&c));
    eprintln!("{:?}", t.elapsed());
}
