from lagrangegen.cli import main

main()
