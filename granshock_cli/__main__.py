from granshock_cli.cli import main

main()
