# The teacher's recording settings and its 180 clean games, sourced by results/clone-fit-exact/run.sh and
# results/clone-dart/run.sh (after they set py and work): rec (the demos options of every dataset), nine
# (the leagues' opponents), and the leagues' 108 games (the shards of results/bc-clone-gap/demos-money)
# and 72 more against CoacAI and Mayari (6 per seat and map, other seeds) in WORK/demos-money and
# WORK/demos-winners.
maps=8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml,NoWhereToRun9x8.xml
rec=(--maps $maps --map-cycles 3000,3000,4000 --max-cycles 3000 --experts CompetitionExpert --seats 0,1
     --representation gridnet --repr-options rotate=true,money=true --utt 2 --conflicts cancel-both)
nine=WorkerRush,LightRush,HeavyRush,RangedRush,WorkerDefense,LightDefense,RandomBiased,CoacAI,Mayari
$py -m beclone demos --out "$work/demos-money" "${rec[@]}" --opponents $nine --games 2 --seed 0
$py -m beclone demos --out "$work/demos-winners" "${rec[@]}" --opponents CoacAI,Mayari --games 6 --seed 5000
