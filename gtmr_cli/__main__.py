from gtmr_cli.main import main

main()
