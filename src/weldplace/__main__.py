from weldplace.cli.main import main

main()
