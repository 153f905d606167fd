from aeroswarm.entry import main

main()
