Rc b 0 {g*1k}
