from lagrangegen.launch import main

main()
